#include "transport/security.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "core/error.h"
#include "core/run_dir.h"
#include "transport/topics.h"
#include "transport/transport.h"

extern char** environ;

namespace budvln::transport {

namespace fs = std::filesystem;

const config::Section<SecurityConfig>& SecurityConfigSection() {
  using C = SecurityConfig;
  static const auto* section =
      &(new config::Section<C>("security"))
           ->Key("enabled", &C::enabled,
                 "DDS Security: authenticated participants, encrypted topics, access control")
           .Key("dir", &C::dir, "Directory made by `budvln security init DIR`")
           .Key("identity", &C::identity,
                "Identity of actor participants (DIR/identities/<identity>); the learner's is "
                "'learner'");
  return *section;
}

std::optional<SecurityFiles> IdentityFiles(const SecurityConfig& config,
                                           const std::string& identity) {
  if (!config.enabled) return std::nullopt;
  if (config.dir.empty()) Fail("security.dir: empty while security.enabled is true");
  const fs::path dir = fs::absolute(config.dir);
  const fs::path id = dir / "identities" / identity;
  SecurityFiles f{(dir / "ca.pem").string(),          (id / "cert.pem").string(),
                  (id / "key.pem").string(),          (dir / "governance.p7s").string(),
                  (dir / "permissions.p7s").string(), (dir / "crl.pem").string()};
  for (const std::string* file :
       {&f.ca, &f.certificate, &f.private_key, &f.governance, &f.permissions, &f.crl}) {
    if (!fs::exists(*file)) {
      Fail("security: '{}' is missing (identity '{}'; made by `budvln security init {}`)", *file,
           identity, config.dir);
    }
  }
  return f;
}

std::optional<SecurityFiles> SecurityFor(const config::Config& config, std::string_view role) {
  const SecurityConfig s = SecurityConfigSection().Read(config);
  return IdentityFiles(s, role == "learner" ? std::string("learner") : s.identity);
}

namespace {

// Runs a tool (no shell), its output captured; throws Error with the output
// on failure.
void Run(const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) Fail("security: pipe: {}", std::generic_category().message(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  std::string output;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) output.append(buffer, n);
  ::close(pipe_fds[0]);
  if (rc != 0)
    Fail("security: cannot run {}: {} (is it installed?)", args[0],
         std::generic_category().message(rc));
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string command;
    for (size_t i = 0; i < std::min<size_t>(args.size(), 3); ++i) command += args[i] + " ";
    for (char& c : output) c = c == '\n' ? ' ' : c;
    Fail("security: `{}...` failed: {}", command, output.substr(0, 400));
  }
}

void MakePrivateDir(const fs::path& dir) {
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace);
}

std::string Iso(std::time_t t) {
  char text[32];
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  return text;
}

std::string Subject(const std::string& identity) { return "CN=" + identity + ",O=budvln"; }

std::vector<std::string> Identities(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "identities")) {
    if (e.is_directory()) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string TopicList(const std::vector<std::string>& topics) {
  std::string out;
  for (const std::string& t : topics) out += "            <topic>" + t + "</topic>\n";
  return out;
}

// The topics an identity publishes and subscribes to (credits of a keep-all
// topic are written by its readers: "<topic>/flow"), in the partitions of
// runs (transport.h): Fast DDS checks every partition of an endpoint against
// the rule's partitions, and a rule without any allows only the default one.
std::string Grant(const std::string& identity, int valid_days) {
  const bool learner = identity == "learner";
  const std::string tasks(Spec(Topic::kTasks).name), rollouts(Spec(Topic::kRollouts).name),
      weights(Spec(Topic::kWeights).name), status(Spec(Topic::kStatus).name),
      control(Spec(Topic::kControl).name);
  const std::vector<std::string> publish =
      learner ? std::vector<std::string>{tasks, weights, control, rollouts + "/flow"}
              : std::vector<std::string>{rollouts, status, tasks + "/flow"};
  const std::vector<std::string> subscribe =
      learner ? std::vector<std::string>{rollouts, status, tasks + "/flow"}
              : std::vector<std::string>{tasks, weights, control, rollouts + "/flow"};
  const std::time_t now = std::time(nullptr);
  return fmt::format(R"(    <grant name="{0}">
      <subject_name>{1}</subject_name>
      <validity>
        <not_before>{2}</not_before>
        <not_after>{3}</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
{4}          </topics>
          <partitions><partition>{6}</partition></partitions>
        </publish>
        <subscribe>
          <topics>
{5}          </topics>
          <partitions><partition>{6}</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
)",
                     identity, Subject(identity), Iso(now - 3600),
                     Iso(now + std::time_t{86400} * valid_days), TopicList(publish),
                     TopicList(subscribe), kAnyRunPartition);
}

const char* kGovernance = R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- budvln run governance (budvln security init): every budvln/* topic
     authenticated, access-controlled and encrypted. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>budvln/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";

void Sign(const fs::path& dir, const std::string& name) {
  Run({"openssl", "smime", "-sign", "-in", (dir / (name + ".xml")).string(), "-text", "-out",
       (dir / (name + ".p7s")).string(), "-signer", (dir / "ca.pem").string(), "-inkey",
       (dir / "private" / "ca.key").string()});
}

void WritePermissions(const fs::path& dir, int valid_days) {
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- budvln run permissions (budvln security init): one grant per identity. -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
      "     xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n";
  const fs::path index = dir / "private" / "revoked";
  const std::string revoked = fs::exists(index) ? ReadFile(index) : "";
  for (const std::string& id : Identities(dir)) {
    if (revoked.find("\n" + id + "\n") == std::string::npos) xml += Grant(id, valid_days);
  }
  xml += "  </permissions>\n</dds>\n";
  WriteFileAtomic(dir / "permissions.xml", xml);
  Sign(dir, "permissions");
}

fs::path CaConfig(const fs::path& dir) { return dir / "private" / "ca.cnf"; }

void GenerateCrl(const fs::path& dir) {
  Run({"openssl", "ca", "-config", CaConfig(dir).string(), "-gencrl", "-out",
       (dir / "crl.pem").string()});
}

// A P-256 private key at `path` (in a 0700 directory), made 0600.
void GenerateKey(const std::string& path) {
  Run({"openssl", "ecparam", "-name", "prime256v1", "-genkey", "-noout", "-out", path});
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
}

void Issue(const fs::path& dir, const std::string& identity, int valid_days) {
  const fs::path id = dir / "identities" / identity;
  MakePrivateDir(id);
  const std::string key = (id / "key.pem").string(), csr = (id / "request.csr").string();
  GenerateKey(key);
  Run({"openssl", "req", "-new", "-key", key, "-subj", "/O=budvln/CN=" + identity, "-out", csr});
  Run({"openssl", "ca", "-batch", "-notext", "-config", CaConfig(dir).string(), "-days",
       std::to_string(valid_days), "-in", csr, "-out", (id / "cert.pem").string()});
  fs::remove(csr);
}

void CheckName(const std::string& identity) {
  const bool ok = !identity.empty() && identity.size() <= 64 &&
                  std::all_of(identity.begin(), identity.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
                  });
  if (!ok) Fail("security: identity '{}' must be 1-64 letters, digits, '-' or '_'", identity);
}

}  // namespace

void InitSecurity(const SecurityInitOptions& o) {
  if (o.actors < 1) Fail("security init: --actors must be at least 1");
  const fs::path dir = fs::absolute(o.dir);
  if (fs::exists(dir / "ca.pem") && !o.force) {
    Fail("security init: '{}' already holds a CA (use --force to replace it and every identity)",
         dir.string());
  }
  if (o.force) {
    for (const char* sub : {"private", "identities"}) fs::remove_all(dir / sub);
  }
  fs::create_directories(dir);
  const fs::path priv = dir / "private";
  MakePrivateDir(priv);
  MakePrivateDir(priv / "issued");
  WriteFileAtomic(priv / "index.txt", "");
  WriteFileAtomic(priv / "serial", "1000\n");
  WriteFileAtomic(priv / "crlnumber", "1000\n");
  WriteFileAtomic(priv / "revoked", "\n");
  WriteFileAtomic(CaConfig(dir),
                  fmt::format(R"(# openssl ca settings of this run's CA (budvln security init)
[ca]
default_ca = budvln_ca
[budvln_ca]
database = {0}/index.txt
new_certs_dir = {0}/issued
certificate = {1}/ca.pem
private_key = {0}/ca.key
serial = {0}/serial
crlnumber = {0}/crlnumber
default_md = sha256
default_days = 365
default_crl_days = 3650
unique_subject = no
policy = budvln_policy
[budvln_policy]
organizationName = supplied
commonName = supplied
)",
                              priv.string(), dir.string()));
  const std::string ca_key = (priv / "ca.key").string();
  GenerateKey(ca_key);
  Run({"openssl", "req", "-x509", "-new", "-key", ca_key, "-sha256", "-days",
       std::to_string(o.valid_days), "-subj", "/O=budvln/CN=budvln run CA", "-out",
       (dir / "ca.pem").string()});
  fs::create_directories(dir / "identities");
  Issue(dir, "learner", o.valid_days);
  for (int i = 1; i <= o.actors; ++i) Issue(dir, "actor-" + std::to_string(i), o.valid_days);
  WriteFileAtomic(dir / "governance.xml", kGovernance);
  Sign(dir, "governance");
  WritePermissions(dir, o.valid_days);
  GenerateCrl(dir);
}

void AddActors(const std::string& d, int actors, int valid_days) {
  const fs::path dir = fs::absolute(d);
  if (!fs::exists(dir / "private" / "ca.key")) {
    Fail("security: '{}' holds no CA key (run `budvln security init` there)", dir.string());
  }
  for (int i = 1; i <= actors; ++i) {
    const std::string id = "actor-" + std::to_string(i);
    if (!fs::exists(dir / "identities" / id)) Issue(dir, id, valid_days);
  }
  WritePermissions(dir, valid_days);
}

void RevokeIdentity(const std::string& d, const std::string& identity) {
  CheckName(identity);
  const fs::path dir = fs::absolute(d);
  const fs::path cert = dir / "identities" / identity / "cert.pem";
  if (!fs::exists(cert)) Fail("security revoke: no identity '{}' in '{}'", identity, dir.string());
  if (!fs::exists(dir / "private" / "ca.key")) {
    Fail("security revoke: '{}' holds no CA key (revoke where the CA lives)", dir.string());
  }
  Run({"openssl", "ca", "-config", CaConfig(dir).string(), "-revoke", cert.string()});
  const fs::path revoked = dir / "private" / "revoked";
  WriteFileAtomic(revoked, ReadFile(revoked) + identity + "\n");
  WritePermissions(dir, 365);
  GenerateCrl(dir);
}

}  // namespace budvln::transport
