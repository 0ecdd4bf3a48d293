// `budvln config show|defaults`: the effective merged config, or every key's
// default with its doc line.
#include <cstdio>

#include "apps/cli.h"

namespace budvln::apps {

void RegisterConfigCommand(CLI::App* app) {
  auto* cmd = app->add_subcommand("config", "Inspect configuration");
  cmd->require_subcommand(1);

  // CLI11 keeps references to option storage: give it static lifetime.
  static ConfigArgs args_storage;
  static bool with_docs_storage = false;
  ConfigArgs* args = &args_storage;
  bool* with_docs = &with_docs_storage;
  auto* show = cmd->add_subcommand("show", "Print the effective config: defaults < file < --set");
  AddConfigOptions(show, args);
  show->add_flag("--docs", *with_docs, "Precede each key by its documentation");
  show->callback(
      [args, with_docs] { std::fputs(LoadConfig(*args).ToYaml(*with_docs).c_str(), stdout); });

  auto* defaults =
      cmd->add_subcommand("defaults", "Print every key with its default and documentation");
  defaults->callback([] { std::fputs(config::Config(FullSchema()).ToYaml(true).c_str(), stdout); });
}

}  // namespace budvln::apps
