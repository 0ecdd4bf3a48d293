// Pieces shared by the `budvln` subcommands: the --config/--set options, the
// schema of every module's config keys, and subcommand registration.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "core/config.h"

namespace budvln::apps {

// The schema of all config keys of all modules, built once.
const config::Schema& FullSchema();

struct ConfigArgs {
  std::string path;               // --config FILE (may be empty: defaults only)
  std::vector<std::string> sets;  // --set key=value, in order
};

// Adds --config and --set to a subcommand.
void AddConfigOptions(CLI::App* command, ConfigArgs* args);

// Defaults, then the file, then the overrides. Throws Error.
config::Config LoadConfig(const ConfigArgs& args);

// Subcommand registration, one function per cmd_*.cc.
void RegisterVersionCommand(CLI::App* app);
void RegisterConfigCommand(CLI::App* app);
void RegisterCompareCommand(CLI::App* app);
void RegisterTransportCommand(CLI::App* app);
void RegisterGenerateCommand(CLI::App* app);
void RegisterDatasetCommand(CLI::App* app);
void RegisterRenderCommand(CLI::App* app);
void RegisterTrainCommands(CLI::App* app);
void RegisterActorCommand(CLI::App* app);
void RegisterSecurityCommand(CLI::App* app);
// `dataset stats` and `dataset baselines`; joins an existing `dataset` command.
void RegisterDatasetStatsCommands(CLI::App* app);

// Builds the whole command line.
void RegisterAllCommands(CLI::App* app);

// Thrown by a subcommand that has already said what happened and wants the
// process to exit with `code` (e.g. 130 after Ctrl-C).
struct ExitStatus {
  int code;
};

// Runs the `budvln` command: parses argv, runs the chosen subcommand, and
// turns errors into one line on stderr. Returns the process exit code:
// 0 on success, 1 when the command failed (budvln::Error), 2 on bad usage,
// or the code of an ExitStatus.
int Main(int argc, char** argv);

}  // namespace budvln::apps
