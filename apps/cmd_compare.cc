// `budvln compare A B`: two evaluations of the same episodes (per-episode
// files eval_<tag>_<split>.jsonl, from `budvln eval` or a training run),
// each with its 95% intervals, and their paired difference B - A per metric
// with its interval and p-value (env/confidence.h: a bootstrap over
// reference paths, episodes matched by id).
#include <cstdio>
#include <filesystem>

#include "apps/cli.h"
#include "apps/eval_report.h"

namespace budvln::apps {

namespace {

struct CompareArgs {
  std::string a, b;
  int resamples = 2000;
  uint64_t seed = 1;
};

std::string Stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

void RunCompare(const CompareArgs& args) {
  env::BootstrapOptions o;
  o.resamples = args.resamples;
  o.seed = args.seed;
  const auto a = env::ReadEvaluation(args.a);
  const auto b = env::ReadEvaluation(args.b);
  std::fputs(FormatTable({{"A", Stem(args.a), env::Summarize(a, o)},
                          {"B", Stem(args.b), env::Summarize(b, o)}})
                 .c_str(),
             stdout);
  std::fputs(
      ("\n" + FormatComparison("A", "B", "shared episodes", env::ComparePaired(a, b, o))).c_str(),
      stdout);
}

}  // namespace

void RegisterCompareCommand(CLI::App* app) {
  static CompareArgs args;
  auto* cmd = app->add_subcommand(
      "compare",
      "Two evaluations of the same episodes (eval_*.jsonl): intervals and paired difference B - A");
  cmd->add_option("a", args.a, "Per-episode evaluation file A")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("b", args.b, "Per-episode evaluation file B")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--resamples", args.resamples, "Bootstrap resamples")
      ->check(CLI::Range(100, 1000000));
  cmd->add_option("--seed", args.seed, "Bootstrap seed");
  cmd->callback([] { RunCompare(args); });
}

}  // namespace budvln::apps
