// End-to-end runs of `budvln train` on the tiny preset, in one process with
// in-process actor threads: imitation learns, the BudVLN phase takes both
// routes, and a run killed with SIGKILL and resumed (several times) ends
// exactly where the uninterrupted run ends.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/rng.h"
#include "core/run_dir.h"
#include "env/dataset.h"
#include "run_fixture.h"
#include "testing.h"

namespace budvln {
namespace {

namespace fs = std::filesystem;
using testing::RunBudvln;
using testing::RunShell;

class TrainTest : public RunTest {
 protected:
  // A pretraining-only run of `updates` IL updates of 4 demonstrations over
  // the memory transport (one actor thread of 4 envs), evaluated on 4
  // val_unseen episodes; `actors` and `learner` are more keys of those
  // sections (YAML flow style, e.g. ", heartbeat_seconds: 0.2").
  fs::path WritePretrainConfig(int updates, const std::string& actors = "",
                               const std::string& learner = "") {
    std::string body = "transport: {backend: memory}\n";
    body += "actors: {in_process: 1, envs: 4" + actors + "}\n";
    body += "pretrain: {updates: " + std::to_string(updates) + ", instructions_per_update: 4}\n";
    body += "learner: {updates: 0" + learner + "}\n";
    return WriteConfig("eval_splits: [val_unseen], eval_max_episodes: 4", body);
  }
  void ExpectKilledRunEndsLikeTheWholeOne(const std::string& body,
                                          const std::vector<std::string>& files);
};

TEST_F(TrainTest, ImitationImprovesSuccessAndBudvlnTakesBothRoutes) {
  // Evaluation on the training split: the claim is that imitation learns the
  // task at all, measured on every one of the 30 episodes.
  const fs::path config =
      WriteConfig("eval_splits: [train], eval_untrained: true",
                  "transport: {backend: memory}\n"
                  "actors: {in_process: 1, envs: 8}\n"
                  "pretrain: {updates: 120, instructions_per_update: 8, lr: 0.002}\n"
                  "learner: {updates: 12, instructions_per_update: 8, group_size: 4, "
                  "publish_every: 2}\n");
  const auto r = RunBudvln("train --config " + config.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::printf("%s\n", r.out.c_str());  // the table, for the test log
  const auto metrics = Metrics();
  const double untrained = EvalSuccess(metrics, "untrained");
  const double pretrained = EvalSuccess(metrics, "pretrained");
  EXPECT_GE(pretrained, untrained + 0.2)
      << "untrained " << untrained << " pretrained " << pretrained;
  int groups = 0, rects = 0, finetune_updates = 0;
  size_t latencies = 0;
  for (const auto& j : metrics) {
    if (j["phase"] != "finetune") continue;
    ++finetune_updates;
    groups += j["routes"]["groups"].get<int>();
    rects += j["routes"]["rectifications"].get<int>();
    // The mean oracle continuation of the update's rectifications.
    const double continuation = j["rect_continuation_steps"].get<double>();
    EXPECT_EQ(continuation > 0, j["routes"]["rectifications"].get<int>() > 0) << j.dump();
    EXPECT_LE(continuation, 500.0);
    // Weights go out every second update, so every rollout of an odd update
    // comes from the weights being trained (lag 0) and every rollout of an
    // even one from weights one update behind (lag 1).
    const int u = j["update"].get<int>();
    const std::string lag = std::to_string((u - 1) % 2);
    EXPECT_EQ(j["policy_lag"].size(), 1u) << j.dump();
    EXPECT_GT(j["policy_lag"].value(lag, 0), 0) << "update " << u << ": " << j.dump();
    const auto& w = j["weights_latency"];
    latencies += w["samples"].get<size_t>();
    EXPECT_GE(w["max_seconds"].get<double>(), w["mean_seconds"].get<double>());
    EXPECT_LT(w["max_seconds"].get<double>(), 60.0);
  }
  EXPECT_GT(latencies, 0u) << "no actor reported how long the weights took";
  EXPECT_EQ(finetune_updates, 12);
  EXPECT_GT(groups, 0) << "no probe succeeded, so GRPO never ran";
  EXPECT_GT(rects, 0) << "no probe failed, so rectification never ran";
  // The table printed at the end has the three rows.
  for (const char* row : {"untrained", "pretrained", "budvln"}) {
    EXPECT_NE(r.out.find(row), std::string::npos) << r.out;
  }
  // With 95% intervals over reference paths, and the fine-tuning's paired
  // difference; the eval lines of metrics.jsonl carry the intervals too.
  EXPECT_NE(r.out.find("bootstrapped over reference paths"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("budvln - pretrained, train (paired, 30 episodes on "), std::string::npos)
      << r.out;
  int intervals = 0;
  for (const auto& j : Metrics()) {
    if (j["phase"] != "eval") continue;
    const auto sr = j["ci95"]["sr"];
    ASSERT_EQ(sr.size(), 2u) << j.dump();
    EXPECT_LE(sr[0].get<double>(), j["metrics"]["sr"].get<double>());
    EXPECT_GE(sr[1].get<double>(), j["metrics"]["sr"].get<double>());
    EXPECT_GT(j["paths"].get<int>(), 0);
    ++intervals;
  }
  EXPECT_EQ(intervals, 3);
  // `budvln compare`: an evaluation against itself differs by exactly zero.
  const std::string before = (runs_.path() / "r" / "eval_pretrained_train.jsonl").string();
  const auto same = RunBudvln("compare " + before + " " + before);
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_NE(same.out.find("SR       +0.0 [+0.0, +0.0]  p = 1.000"), std::string::npos) << same.out;
  const std::string after = (runs_.path() / "r" / "eval_budvln_train.jsonl").string();
  const auto gain = RunBudvln("compare " + before + " " + after);
  ASSERT_EQ(gain.code, 0) << gain.err;
  EXPECT_NE(gain.out.find("B - A, shared episodes (paired, 30 episodes"), std::string::npos)
      << gain.out;
  // Pooled over two pairs (here the same pair twice, as two seeds of one
  // split would be): the same mean difference over twice the episodes; the
  // paths are shared within a stratum and kept apart across strata.
  const std::string pair = " " + before + " " + after;
  const auto one = RunBudvln("compare --json" + pair);
  const auto shared = RunBudvln("compare --json" + pair + pair + " --strata train,train");
  const auto apart = RunBudvln("compare --json" + pair + pair + " --strata train,other");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(shared.code, 0) << shared.err;
  ASSERT_EQ(apart.code, 0) << apart.err;
  const auto j1 = nlohmann::json::parse(one.out), js = nlohmann::json::parse(shared.out),
             ja = nlohmann::json::parse(apart.out);
  EXPECT_EQ(js["pairs"], 2);
  EXPECT_EQ(js["difference"]["episodes"], 60);
  EXPECT_EQ(js["difference"]["paths"], j1["difference"]["paths"]);
  EXPECT_EQ(ja["difference"]["paths"], 2 * j1["difference"]["paths"].get<int>());
  EXPECT_DOUBLE_EQ(js["difference"]["metrics"]["sr"]["mean"].get<double>(),
                   j1["difference"]["metrics"]["sr"]["mean"].get<double>());
  EXPECT_DOUBLE_EQ(js["b"]["metrics"]["sr"]["mean"].get<double>(),
                   j1["b"]["metrics"]["sr"]["mean"].get<double>());
  const auto odd = RunBudvln("compare" + pair + " " + before);
  EXPECT_NE(odd.code, 0);
  EXPECT_NE(odd.err.find("3 files given; they come in pairs"), std::string::npos) << odd.err;
  const auto strata = RunBudvln("compare" + pair + " --strata a,b");
  EXPECT_NE(strata.code, 0);
  EXPECT_NE(strata.err.find("--strata has 2 labels for 1 pairs"), std::string::npos) << strata.err;
  EXPECT_TRUE(fs::exists(runs_.path() / "r" / "curves.png"));
  const fs::path predictions = runs_.path() / "r" / "predictions_budvln_train.json";
  ASSERT_TRUE(fs::exists(predictions));

  // The agent's own path of one evaluated episode, as a video and a strip.
  const auto p = nlohmann::json::parse(ReadFile(predictions));
  const std::string episode = p.begin().key();
  const size_t steps = p.begin().value().size();
  const fs::path strip = runs_.path() / "strip.png", video = runs_.path() / "agent.avi";
  const auto render =
      RunBudvln("render --config " + config.string() + " --dataset " + data_->path().string() +
                " --split train --episode " + episode + " --predictions " + predictions.string() +
                " --strip " + strip.string() + " --strip-frames 4 --video " + video.string());
  ASSERT_EQ(render.code, 0) << render.err;
  EXPECT_NE(render.out.find(std::to_string(steps) + " frames of 64x64 at 10.0 fps (agent path"),
            std::string::npos)
      << render.out;
  EXPECT_NE(render.out.find("4 frames of 64x64"), std::string::npos) << render.out;
  const std::string png = ReadFile(strip);
  ASSERT_GT(png.size(), 24u);
  // PNG IHDR: width and height, big-endian, at bytes 16 and 20.
  const auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
           (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 4u * 64 + 3 * 2);
  EXPECT_EQ(be32(20), 64u);
  EXPECT_GT(fs::file_size(video), 1000u);
  const auto missing =
      RunBudvln("render --config " + config.string() + " --dataset " + data_->path().string() +
                " --split train --episode 999999 --predictions " + predictions.string() +
                " --strip " + strip.string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("no episode 999999"), std::string::npos) << missing.err;
}

// Runs `body` whole (run "whole") and again killed with SIGKILL a few commits
// after each (re)start and resumed (run "cut"); the two must end with the same
// `files`, metrics and printed table.
void TrainTest::ExpectKilledRunEndsLikeTheWholeOne(const std::string& body,
                                                   const std::vector<std::string>& files) {
  const fs::path config = WriteConfig("eval_splits: [val_unseen]", body);
  const std::string bin = (testing::BinaryDir() / "budvln").string();
  auto r = RunBudvln("train --config " + config.string() + " --set run.name=whole");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string whole_out = r.out;

  Rng rng = Rng::Stream(7, "kills", 0);
  const fs::path run = runs_.path() / "cut";
  int kills = 0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    const std::string flag = attempt == 0 ? "" : " --resume";
    const std::string log = (runs_.path() / ("attempt" + std::to_string(attempt))).string();
    const auto started =
        RunShell(bin + " train --config " + config.string() + " --set run.name=cut" + flag + " >" +
                 log + ".out 2>" + log + ".err & echo $!");
    const pid_t pid = std::stoi(started.out);
    const int start_sequence = Sequence(run);
    const int wait_for = 1 + static_cast<int>(rng.UniformInt(3));
    bool exited = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
    while (std::chrono::steady_clock::now() < deadline) {
      if (::kill(pid, 0) != 0 || RunShell("ps -o stat= -p " + std::to_string(pid)).out[0] == 'Z') {
        exited = true;
        break;
      }
      if (Sequence(run) >= start_sequence + wait_for) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (exited) {
      RunShell("wait " + std::to_string(pid));
      break;
    }
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    ++kills;
    RunShell("while kill -0 " + std::to_string(pid) + " 2>/dev/null; do sleep 0.05; done");
  }
  ASSERT_GE(kills, 2) << "the run ended before it could be interrupted twice";
  // Whatever remains after the last kill.
  r = RunBudvln("train --config " + config.string() + " --set run.name=cut --resume");
  ASSERT_EQ(r.code, 0) << r.err;

  const fs::path whole = runs_.path() / "whole";
  for (const std::string& file : files) {
    ASSERT_TRUE(fs::exists(whole / file)) << file << ": the run made no such file";
    EXPECT_TRUE(ReadFile(whole / file) == ReadFile(run / file)) << file << " differs";
  }
  EXPECT_EQ(Timeless(Metrics("whole")), Timeless(Metrics("cut")));
  // The printed table is the same too (the resumed run prints the stored rows).
  const auto table = [](const std::string& out) {
    const size_t from = out.find("policy"), to = out.find("run directory");
    return from == std::string::npos ? out : out.substr(from, to - from);
  };
  EXPECT_EQ(table(whole_out), table(r.out));
}

TEST_F(TrainTest, KilledAndResumedRunsEndExactlyLikeTheUninterruptedOne) {
  // eval_every: the evaluations inside the phases (pretraining's too) are
  // resumed stages too.
  ExpectKilledRunEndsLikeTheWholeOne(
      "transport: {backend: memory}\n"
      "actors: {in_process: 2, envs: 3}\n"
      "pretrain: {updates: 16, instructions_per_update: 4, eval_every: 7}\n"
      "learner: {updates: 12, instructions_per_update: 4, group_size: 3, checkpoint_every: 2, "
      "eval_every: 5}\n",
      {"pretrained.ckpt", "finetuned.ckpt", "eval_pretrain-7_val_unseen.jsonl",
       "eval_pretrain-14_val_unseen.jsonl", "eval_pretrained_val_unseen.jsonl",
       "eval_finetune-5_val_unseen.jsonl", "eval_finetune-10_val_unseen.jsonl",
       "eval_budvln_val_unseen.jsonl", "predictions_budvln_val_unseen.json"});
}

TEST_F(TrainTest, KilledAndResumedDaggerRunsEndExactlyLikeTheUninterruptedOne) {
  // DAgger commits after every iteration, with its aggregated dataset.
  ExpectKilledRunEndsLikeTheWholeOne(
      "transport: {backend: memory}\n"
      "actors: {in_process: 2, envs: 3}\n"
      "pretrain: {updates: 8, instructions_per_update: 4}\n"
      "learner: {method: dagger, instructions_per_update: 4, dagger_iterations: 5, "
      "dagger_episodes_per_iteration: 4, dagger_epochs: 1}\n",
      {"pretrained.ckpt", "finetuned.ckpt", "eval_dagger_val_unseen.jsonl"});
}

TEST_F(TrainTest, DaggerAggregatesItsIterationsWithinTheMemoryBudget) {
  // Pixels (the encoder is not frozen): 1 MB holds only a few trajectories.
  const fs::path config = WriteConfig(
      "eval_splits: [val_unseen], eval_max_episodes: 4",
      "transport: {backend: memory}\n"
      "actors: {in_process: 1, envs: 4}\n"
      "pretrain: {updates: 4, instructions_per_update: 4, freeze_visual_in_finetune: false}\n"
      "learner: {method: dagger, instructions_per_update: 3, dagger_iterations: 3, "
      "dagger_episodes_per_iteration: 4, dagger_epochs: 2, dagger_memory_mb: 1, eval_every: 3}\n");
  const auto r = RunBudvln("train --config " + config.string());
  ASSERT_EQ(r.code, 0) << r.err;
  int iteration = 0, updates = 0;
  std::vector<int> sizes;  // aggregate trajectories at each iteration's first update
  double last_mb = 0;
  uint64_t evicted = 0;
  std::vector<std::string> evals;
  for (const auto& j : Metrics()) {
    if (j["phase"] == "eval") evals.push_back(j["tag"].get<std::string>());
    if (j["phase"] != "finetune") continue;
    ++updates;
    const auto& d = j["dagger"];
    EXPECT_EQ(j["routes"]["dagger"].get<int>() > 0, true) << j.dump();
    if (d["iteration"].get<int>() != iteration) {
      iteration = d["iteration"].get<int>();
      sizes.push_back(d["aggregate_trajectories"].get<int>());
      EXPECT_FLOAT_EQ(d["beta"].get<float>(), static_cast<float>(std::pow(0.75, iteration)));
      EXPECT_GT(j["env_steps"].get<uint64_t>(), 0u);
    }
    last_mb = d["aggregate_mb"].get<double>();
    evicted = d["evicted"].get<uint64_t>();
  }
  EXPECT_EQ(iteration, 3);
  ASSERT_EQ(sizes.size(), 3u);
  EXPECT_LE(last_mb, 1.0);
  EXPECT_GT(evicted, 0u) << "the budget never evicted: make the test's budget smaller";
  // Each iteration's epochs cover the aggregate of that iteration.
  int expected_updates = 0;
  for (int n : sizes) expected_updates += 2 * ((n + 2) / 3);
  EXPECT_EQ(updates, expected_updates);
  // eval_every 3: after the first iteration reaching 3, 6, ... updates (not the last).
  EXPECT_FALSE(evals.empty());
  EXPECT_EQ(std::count_if(evals.begin(), evals.end(),
                          [](const std::string& t) { return t.rfind("finetune-", 0) == 0; }) >= 1,
            true);
}

TEST_F(TrainTest, APretrainedCheckpointIsASharedStart) {
  const fs::path config = WritePretrainConfig(6);
  auto r = RunBudvln("train --config " + config.string() + " --set run.name=a");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path a = runs_.path() / "a", b = runs_.path() / "b";
  r = RunBudvln("train --config " + config.string() +
                " --set run.name=b --set pretrain.checkpoint=" + (a / "pretrained.ckpt").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(ReadFile(a / "pretrained.ckpt") == ReadFile(b / "pretrained.ckpt"));
  EXPECT_EQ(ReadFile(a / "eval_pretrained_val_unseen.jsonl"),
            ReadFile(b / "eval_pretrained_val_unseen.jsonl"));
  for (const auto& j : Metrics("b")) EXPECT_NE(j["phase"], "pretrain") << "b pretrained again";
  // The paper's recipe: fine-tune LoRA adapters alone from a checkpoint that
  // has none. Fresh adapters change nothing, so the start evaluates as a's.
  r = RunBudvln(
      "train --config " + config.string() +
      " --set run.name=lora --set pretrain.checkpoint=" + (a / "pretrained.ckpt").string() +
      " --set model.lora_rank=2 --set model.frozen_groups=[visual,instruction,state,head]"
      " --set learner.updates=2 --set learner.instructions_per_update=4"
      " --set learner.group_size=3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadFile(a / "eval_pretrained_val_unseen.jsonl"),
            ReadFile(runs_.path() / "lora" / "eval_pretrained_val_unseen.jsonl"));
  int lora_updates = 0;
  for (const auto& j : Metrics("lora")) lora_updates += j["phase"] == "finetune";
  EXPECT_EQ(lora_updates, 2);
  r = RunBudvln("train --config " + config.string() +
                " --set run.name=c --set pretrain.checkpoint=/nonexistent/x.ckpt");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("/nonexistent/x.ckpt"), std::string::npos) << r.err;
}

// Depth and RGB-D policies (model.inputs) through the whole pipeline: the
// actors render depth, ship it as 16 bits, the learner pretrains on it,
// fine-tunes with BudVLN and both policies are evaluated; a checkpoint of
// one input kind is refused by a run of another, naming the file.
TEST_F(TrainTest, DepthAndRgbdPoliciesTrainFineTuneAndEvaluate) {
  const fs::path config = WritePretrainConfig(4);
  for (const std::string inputs : {"depth", "rgbd"}) {
    SCOPED_TRACE(inputs);
    const auto r = RunBudvln("train --config " + config.string() + " --set run.name=" + inputs +
                             " --set model.inputs=" + inputs +
                             " --set learner.updates=2 --set learner.instructions_per_update=4"
                             " --set learner.group_size=3");
    ASSERT_EQ(r.code, 0) << r.err;
    const fs::path run = runs_.path() / inputs;
    EXPECT_TRUE(fs::exists(run / "pretrained.ckpt"));
    EXPECT_TRUE(fs::exists(run / "finetuned.ckpt"));
    int pretrain = 0, finetune = 0, eval = 0;
    for (const auto& j : Metrics(inputs)) {
      pretrain += j["phase"] == "pretrain";
      finetune += j["phase"] == "finetune";
      eval += j["phase"] == "eval";
    }
    EXPECT_EQ(pretrain, 4);
    EXPECT_EQ(finetune, 2);
    EXPECT_GE(eval, 2) << "the pretrained and the fine-tuned policies are evaluated";
    EXPECT_FALSE(ReadFile(run / "eval_pretrained_val_unseen.jsonl").empty());
    EXPECT_FALSE(ReadFile(run / "eval_budvln_val_unseen.jsonl").empty());
  }
  const fs::path depth_ckpt = runs_.path() / "depth" / "pretrained.ckpt";
  const auto r = RunBudvln("train --config " + config.string() +
                           " --set run.name=mixed --set model.inputs=rgb"
                           " --set pretrain.checkpoint=" +
                           depth_ckpt.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(depth_ckpt.string()), std::string::npos) << r.err;
}

// A unimodal baseline (data.train_blind=instruction) learns nothing from the
// words: trained and evaluated on a copy of the dataset whose every word is
// another one, it ends with the same weights and the same evaluations, while
// the agent that is told the instructions does not.
TEST_F(TrainTest, AnInstructionBlindRunIsTheSameWhateverTheWords) {
  testing::TempDir other;
  for (const std::string& split : env::ListSplits(data_->path().string())) {
    env::Dataset d = env::ReadDataset(data_->path().string(), split);
    const auto words = static_cast<int32_t>(d.vocab.size()) - 2;  // PAD and UNK stay
    for (Episode& e : d.episodes) {
      for (int32_t& t : e.instruction_tokens) {
        if (t >= 2) t = 2 + (t - 2 + 1) % words;
      }
    }
    env::WriteDataset(d, other.path().string());
  }
  const fs::path config = WritePretrainConfig(4);
  auto run = [&](const std::string& name, const std::string& blind, const fs::path& data) {
    const auto r =
        RunBudvln("train --config " + config.string() + " --set run.name=" + name +
                  " --set data.train_blind=" + blind + " --set data.dir=" + data.string());
    EXPECT_EQ(r.code, 0) << r.err;
    return std::pair(ReadFile(runs_.path() / name / "pretrained.ckpt"),
                     ReadFile(runs_.path() / name / "eval_pretrained_val_unseen.jsonl"));
  };
  const auto blind = run("blind", "instruction", data_->path());
  const auto blind_other = run("blind_other", "instruction", other.path());
  EXPECT_TRUE(blind.first == blind_other.first) << "the words reached the learner";
  EXPECT_EQ(blind.second, blind_other.second) << "the words reached the actors";
  const auto told = run("told", "none", data_->path());
  const auto told_other = run("told_other", "none", other.path());
  EXPECT_FALSE(told.first == told_other.first);
  EXPECT_FALSE(told.first == blind.first);
  for (const auto& j : Metrics("blind")) {
    if (j["phase"] == "eval") {
      EXPECT_EQ(j["blind"], "instruction");
    }
  }
  for (const auto& j : Metrics("told")) {
    if (j["phase"] == "eval") {
      EXPECT_EQ(j["blind"], "none");
    }
  }
}

// A run whose whole process is stopped (SIGSTOP: a suspended VM, a
// scheduler's preemption) longer than the actor timeout and the no-actor
// wait together (5 s against 1 + 2: margins for a loaded test host), then
// continued, carries on where it was: the time it was stopped
// does not count against its in-process actors. It ends as the run never
// stopped.
// (Before liveness counted only polled time, such a run failed when the
// learner polled before the continued actors' first heartbeat: seen with a
// 0.5 s timeout and 1 s wait; the race means the old code could also pass.
// tests/learner/learner_loop_test.cc pins it down on a clock it moves.)
TEST_F(TrainTest, ARunStoppedAndContinuedCarriesOn) {
  const fs::path config = WritePretrainConfig(
      30, ", heartbeat_seconds: 0.2", ", actor_timeout_seconds: 1, wait_for_actors_seconds: 2");
  auto r = RunBudvln("train --config " + config.string() + " --set run.name=whole");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string bin = (testing::BinaryDir() / "budvln").string();
  const fs::path log = runs_.path() / "stopped.err";
  const auto started = RunShell(
      "{ " + bin + " train --config " + config.string() + " --set run.name=stopped >/dev/null 2>" +
      log.string() + "; echo $? >" + log.string() + ".code; } >/dev/null 2>&1 & echo $!");
  // $! is the subshell; the budvln process is its child.
  const std::string shell = std::to_string(std::stoi(started.out));
  auto updates = [&] {
    std::ifstream in(runs_.path() / "stopped" / "metrics.jsonl");
    int n = 0;
    for (std::string line; std::getline(in, line);) n += line.find("\"pretrain\"") != line.npos;
    return n;
  };
  for (int pause = 0; pause < 3; ++pause) {
    const int at = 5 + 8 * pause;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
    while (updates() < at && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_GE(updates(), at) << ReadFile(log);
    std::string pid = RunShell("pgrep -P " + shell).out;
    pid.erase(pid.find_last_not_of(" \n") + 1);
    ASSERT_FALSE(pid.empty());
    RunShell("kill -STOP " + pid + "; sleep 5; kill -CONT " + pid);
  }
  RunShell("while kill -0 " + shell + " 2>/dev/null; do sleep 0.05; done");
  EXPECT_EQ(ReadFile(log.string() + ".code"), "0\n") << ReadFile(log);
  for (const char* file : {"pretrained.ckpt", "eval_pretrained_val_unseen.jsonl"}) {
    EXPECT_TRUE(ReadFile(runs_.path() / "whole" / file) ==
                ReadFile(runs_.path() / "stopped" / file))
        << file << " differs";
  }
}

TEST_F(TrainTest, CtrlCCheckpointsStopsCleanlyAndResumeFinishesTheSameRun) {
  const std::string body =
      "transport: {backend: memory}\n"
      "actors: {in_process: 2, envs: 3}\n"
      "pretrain: {updates: 12, instructions_per_update: 4}\n"
      "learner: {updates: 6, instructions_per_update: 4, group_size: 3, checkpoint_every: 50}\n";
  const fs::path config = WriteConfig("eval_splits: [val_unseen]", body);
  auto r = RunBudvln("train --config " + config.string() + " --set run.name=whole");
  ASSERT_EQ(r.code, 0) << r.err;

  // checkpoint_every is larger than the run: only stage ends and the Ctrl-C
  // commit write state, so a resumed run that ends right proves the latter.
  const std::string bin = (testing::BinaryDir() / "budvln").string();
  const fs::path log = runs_.path() / "cut.err";
  const pid_t pid = static_cast<pid_t>(
      std::stol(RunShell(bin + " train --config " + config.string() +
                         " --set run.name=cut >/dev/null 2>" + log.string() + " & echo $!")
                    .out));
  const fs::path metrics = runs_.path() / "cut" / "metrics.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (testing::CountLines(fs::exists(metrics) ? ReadFile(metrics) : "") < 4 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const auto waited = RunShell("for i in $(seq 1 600); do kill -0 " + std::to_string(pid) +
                               " 2>/dev/null || exit 0; sleep 0.05; done; exit 1");
  ASSERT_EQ(waited.code, 0) << "no exit within 30 s of Ctrl-C";
  const std::string err = ReadFile(log);
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  const int committed = Sequence(runs_.path() / "cut");
  EXPECT_GE(committed, 1) << "Ctrl-C committed nothing";

  r = RunBudvln("train --config " + config.string() + " --set run.name=cut --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path whole = runs_.path() / "whole", cut = runs_.path() / "cut";
  for (const char* file : {"pretrained.ckpt", "finetuned.ckpt", "eval_budvln_val_unseen.jsonl"}) {
    EXPECT_TRUE(ReadFile(whole / file) == ReadFile(cut / file)) << file << " differs";
  }
  EXPECT_EQ(Timeless(Metrics("whole")), Timeless(Metrics("cut")));
}

}  // namespace
}  // namespace budvln
