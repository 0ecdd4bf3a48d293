// Helpers of the generator tests: generating the tiny preset into a
// directory and comparing directory trees byte for byte.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "gen/generate.h"

namespace budvln::env::gen::testing {

// Options of the tiny preset (gen_config.h kTinySizes) writing to `out`.
inline GenerateOptions TinyOptions(const std::filesystem::path& out, uint64_t seed, int threads) {
  GenerateOptions o;
  o.sizes = kTinySizes;
  o.seed = seed;
  o.gen.threads = threads;
  o.gen.rxr_fraction = 0.2;
  o.out_dir = out.string();
  return o;
}

// Every regular file under `root` (relative path -> contents).
std::map<std::string, std::string> ReadTree(const std::filesystem::path& root);

}  // namespace budvln::env::gen::testing
