#include "apps/cli.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/error.h"

namespace budvln::apps {
namespace {

// An exception that escapes a thread we do not own (Fast DDS's) ends the
// process; say so in one line, with what a user can do about it. The known
// case: Fast DDS's shared-memory mutexes (data-sharing, SHM transport) left
// locked by a process killed with SIGKILL on the same host time out in a
// Fast DDS thread (docs/distributed.md, "Faults").
[[noreturn]] void OnTerminate() {
  std::string what = "no exception";
  if (const std::exception_ptr e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      what = x.what();
    } catch (...) {
      what = "an exception of unknown type";
    }
  }
  std::fprintf(stderr,
               "budvln: fatal: %s (a library thread failed; a training run keeps its last "
               "committed state: continue it with --resume)\n",
               OneLine(what).c_str());
  std::abort();
}

}  // namespace

void AddConfigOptions(CLI::App* command, ConfigArgs* args) {
  command->add_option("-c,--config", args->path, "YAML config file (keys: configs/defaults.yaml)")
      ->check(CLI::ExistingFile);
  command->add_option("--set", args->sets, "Override a key: --set a.b.c=value (repeatable)")
      ->take_all()
      ->allow_extra_args(false);
}

config::Config LoadConfig(const ConfigArgs& args) {
  return config::Config::Load(FullSchema(), args.path, args.sets);
}

void RegisterAllCommands(CLI::App* app) {
  RegisterVersionCommand(app);
  RegisterConfigCommand(app);
  RegisterCompareCommand(app);
  RegisterTransportCommand(app);
  RegisterGenerateCommand(app);
  RegisterDatasetCommand(app);
  RegisterRenderCommand(app);
  RegisterTrainCommands(app);
  RegisterActorCommand(app);
  RegisterSecurityCommand(app);
  RegisterDatasetStatsCommands(app);  // after any other `dataset` subcommands
}

int Main(int argc, char** argv) {
  std::set_terminate(OnTerminate);
  CLI::App app{"budvln: actor-learner training of vision-language navigation agents", "budvln"};
  app.require_subcommand(1);
  app.fallthrough();
  RegisterAllCommands(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (char& c : msg) {
      if (c == '\n') c = ' ';
    }
    std::fprintf(stderr, "budvln: error: %s (see 'budvln --help')\n", msg.c_str());
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "budvln: error: %s\n", e.what());
    return 1;
  } catch (const ExitStatus& e) {
    return e.code;
  }
  return 0;
}

}  // namespace budvln::apps
