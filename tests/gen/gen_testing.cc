#include "gen_testing.h"

#include <fstream>
#include <sstream>

namespace budvln::env::gen::testing {

std::map<std::string, std::string> ReadTree(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    files[std::filesystem::relative(entry.path(), root).string()] = ss.str();
  }
  return files;
}

}  // namespace budvln::env::gen::testing
