// DDS Security for a run: who may join the domain and what each may publish.
//
// `budvln security init DIR --actors N` (InitSecurity) makes, with openssl:
//
//   DIR/ca.pem, DIR/private/ca.key    the run's CA (key 0600 in a 0700 dir)
//   DIR/governance.xml, .p7s          the domain rules, signed by the CA:
//                                     unauthenticated participants refused,
//                                     join access control on, discovery and
//                                     liveliness encrypted, every budvln/*
//                                     topic with read and write access
//                                     control and AES-GCM encrypted data and
//                                     submessages
//   DIR/permissions.xml, .p7s         one grant per identity, signed by the CA
//   DIR/crl.pem                       revoked certificates (empty at first)
//   DIR/identities/<name>/cert.pem    learner, actor-1 ... actor-N
//   DIR/identities/<name>/key.pem     (0600, in a 0700 dir)
//
// Grants: the learner publishes tasks, weights and control (and the credits
// of the rollouts topic) and subscribes to rollouts and status; an actor
// publishes rollouts and status (and task credits) and subscribes to tasks,
// weights and control. Everything else is denied.
//
// A config turns it on with `security: {enabled: true, dir: DIR}`; the
// learner's participant uses the `learner` identity, actors (processes and
// in-process threads) `security.identity` (default actor-1). A remote
// machine needs DIR's public files plus its own identity directory only
// (docs/security.md): never the CA key.
//
// Thread safety: functions are reentrant; InitSecurity / RevokeIdentity must
// not run concurrently on the same DIR.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "core/config.h"

namespace budvln::transport {

struct SecurityConfig {
  bool enabled = false;
  std::string dir;                   // made by `budvln security init`
  std::string identity = "actor-1";  // of actor participants (the learner's is "learner")
};
const config::Section<SecurityConfig>& SecurityConfigSection();

// The files one participant presents (absolute paths).
struct SecurityFiles {
  std::string ca, certificate, private_key, governance, permissions, crl;
};

// The files of `identity` under config.dir, or nullopt when security is off.
// Throws Error naming the missing file or the key (security.dir).
std::optional<SecurityFiles> IdentityFiles(const SecurityConfig& config,
                                           const std::string& identity);

// The role of a participant decides its identity: "learner" or "actor".
std::optional<SecurityFiles> SecurityFor(const config::Config& config, std::string_view role);

struct SecurityInitOptions {
  std::string dir;
  int actors = 4;        // identities actor-1 ... actor-N
  int valid_days = 365;  // certificates and grants
  bool force = false;    // replace an existing DIR's contents
};
// Throws Error (the openssl step that failed, with its message) on failure;
// refuses a DIR that already holds a CA unless force.
void InitSecurity(const SecurityInitOptions& options);

// Adds actor identities actor-(N+1) ... up to `actors` to an existing DIR
// (new certificates, grants re-signed). Existing identities are kept.
void AddActors(const std::string& dir, int actors, int valid_days = 365);

// Revokes an identity: its certificate goes into DIR/crl.pem and its grant
// leaves permissions.xml (re-signed). Participants load the CRL when they
// start: restart the learner (and hand the new crl.pem to every host).
void RevokeIdentity(const std::string& dir, const std::string& identity);

}  // namespace budvln::transport
