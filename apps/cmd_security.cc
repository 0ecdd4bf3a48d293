// `budvln security init|add-actors|revoke`: the run's DDS Security material
// (transport/security.h, docs/security.md).
#include <cstdio>
#include <string>

#include "apps/cli.h"
#include "transport/security.h"

namespace budvln::apps {

void RegisterSecurityCommand(CLI::App* app) {
  auto* cmd =
      app->add_subcommand("security", "DDS Security: the run's CA, identities, permissions");
  cmd->require_subcommand(1);

  // CLI11 keeps references to option storage: give it static lifetime.
  static transport::SecurityInitOptions init_storage;
  static std::string identity_storage;
  static int add_actors_storage = 1;
  static std::string add_dir_storage;
  transport::SecurityInitOptions* init = &init_storage;

  auto* init_cmd = cmd->add_subcommand(
      "init", "Make a CA, the learner's and N actors' identities and the signed documents in DIR");
  init_cmd->add_option("dir", init->dir, "Directory to create")->required();
  init_cmd->add_option("--actors", init->actors, "Actor identities: actor-1 ... actor-N")
      ->check(CLI::Range(1, 10000));
  init_cmd->add_option("--days", init->valid_days, "Validity of certificates and grants")
      ->check(CLI::Range(1, 36500));
  init_cmd->add_flag("--force", init->force, "Replace the CA and every identity already in DIR");
  init_cmd->callback([init] {
    transport::InitSecurity(*init);
    std::printf(
        "security material in %s: CA, identities learner and actor-1..actor-%d, signed "
        "governance and permissions, CRL.\nuse it with `security: {enabled: true, dir: %s}`; "
        "an actor on another host needs ca.pem, governance.p7s, permissions.p7s, crl.pem and "
        "its identities/<name>/ only (docs/security.md)\n",
        init->dir.c_str(), init->actors, init->dir.c_str());
  });

  auto* add_cmd = cmd->add_subcommand(
      "add-actors", "Issue identities up to actor-N in DIR and re-sign the permissions");
  add_cmd->add_option("dir", add_dir_storage, "Directory made by `security init`")->required();
  add_cmd->add_option("--actors", add_actors_storage, "Identities actor-1 ... actor-N in all")
      ->required()
      ->check(CLI::Range(1, 10000));
  add_cmd->callback([] {
    transport::AddActors(add_dir_storage, add_actors_storage);
    std::printf("%s: identities up to actor-%d; permissions re-signed\n", add_dir_storage.c_str(),
                add_actors_storage);
  });

  auto* revoke_cmd = cmd->add_subcommand(
      "revoke", "Revoke an identity: into crl.pem, out of the permissions (restart the learner)");
  revoke_cmd->add_option("dir", add_dir_storage, "Directory made by `security init`")->required();
  revoke_cmd->add_option("identity", identity_storage, "e.g. actor-3")->required();
  revoke_cmd->callback([] {
    transport::RevokeIdentity(add_dir_storage, identity_storage);
    std::printf(
        "%s revoked: copy %s/crl.pem and permissions.p7s to every host and restart the "
        "learner\n",
        identity_storage.c_str(), add_dir_storage.c_str());
  });
}

}  // namespace budvln::apps
