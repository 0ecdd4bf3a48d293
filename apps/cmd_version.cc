// `budvln version`: this binary's version, build and each dependency's version.
#include <cstdio>
#include <sstream>

#include "apps/build_info.h"
#include "apps/cli.h"

namespace budvln::apps {

void RegisterVersionCommand(CLI::App* app) {
  auto* cmd = app->add_subcommand("version", "Print budvln's version and its dependencies'");
  cmd->callback([] {
    std::printf("budvln %s (%s, %s", build_info::kVersion, build_info::kBuildType,
                build_info::kCompiler);
    if (*build_info::kIsaFlags) std::printf(", %s", build_info::kIsaFlags);
    if (*build_info::kSanitizers) std::printf(", sanitizers %s", build_info::kSanitizers);
    std::printf(")\n");
    std::istringstream deps(build_info::kDependencies);
    for (std::string line; std::getline(deps, line);) {
      if (line.empty()) continue;
      const auto eq = line.find('=');
      std::printf("  %-16s %s\n", line.substr(0, eq).c_str(), line.substr(eq + 1).c_str());
    }
  });
}

}  // namespace budvln::apps
