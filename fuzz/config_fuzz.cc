// Config files (core/config.h) on arbitrary text, against the schema of the
// core, env, transport and security sections: either a one-line Error or a
// config whose YAML form loads back to the same config. Any other exception
// escapes and is reported by libFuzzer.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/config.h"
#include "core/error.h"
#include "core/run_dir.h"
#include "env/env_config.h"
#include "fuzz_io.h"
#include "transport/security.h"
#include "transport/transport.h"

namespace {

const budvln::config::Schema& TestSchema() {
  static const auto* schema = [] {
    auto* s = new budvln::config::Schema();
    budvln::RunConfigSection().Declare(s);
    budvln::env::EnvConfigSection().Declare(s);
    budvln::env::NavMeshConfigSection().Declare(s);
    budvln::transport::TransportConfigSection().Declare(s);
    budvln::transport::SecurityConfigSection().Declare(s);
    return s;
  }();
  return *schema;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using budvln::config::Config;
  static const std::string path = budvln::fuzz::ScratchPath("config.yaml");
  static const std::string again = budvln::fuzz::ScratchPath("again.yaml");
  budvln::fuzz::WriteScratch(path, data, size);
  std::string yaml;
  try {
    yaml = Config::Load(TestSchema(), path, {}).ToYaml();
  } catch (const budvln::Error& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) std::abort();  // one line
    return 0;
  }
  budvln::fuzz::WriteScratch(again, reinterpret_cast<const uint8_t*>(yaml.data()), yaml.size());
  if (Config::Load(TestSchema(), again, {}).ToYaml() != yaml) std::abort();  // not a fixed point
  return 0;
}
