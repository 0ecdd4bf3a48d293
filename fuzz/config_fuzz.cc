// Config files (core/config.h) on arbitrary text, against the full schema the
// `budvln` command uses (apps::FullSchema: every section, so the shipped
// configs are valid seeds): either a one-line Error or a config whose YAML
// form loads back to the same config. Any other exception escapes and is
// reported by libFuzzer.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "apps/cli.h"
#include "core/config.h"
#include "core/error.h"
#include "fuzz_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using budvln::config::Config;
  static const std::string path = budvln::fuzz::ScratchPath("config.yaml");
  static const std::string again = budvln::fuzz::ScratchPath("again.yaml");
  budvln::fuzz::WriteScratch(path, data, size);
  std::string yaml;
  try {
    yaml = Config::Load(budvln::apps::FullSchema(), path, {}).ToYaml();
  } catch (const budvln::Error& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) std::abort();  // one line
    return 0;
  }
  budvln::fuzz::WriteScratch(again, reinterpret_cast<const uint8_t*>(yaml.data()), yaml.size());
  if (Config::Load(budvln::apps::FullSchema(), again, {}).ToYaml() != yaml)
    std::abort();  // not a fixed point
  return 0;
}
