// The run state store: what a checkpoint commits and what Load gives back.
#include "learner/run_state.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "core/run_dir.h"
#include "members.h"
#include "testing.h"

namespace budvln::learner {
namespace {

namespace fs = std::filesystem;

RunState Sample() {
  RunState s;
  s.finished = {"pretrain", "eval/pretrained/val_unseen"};
  env::MeanMetrics m;
  m.episodes = 12, m.distance_to_goal = 3.25, m.success = 0.5, m.oracle_success = 0.75;
  m.spl = 0.4375, m.ndtw = 0.6, m.sdtw = 0.3, m.path_length = 7.125, m.steps_taken = 41.5;
  m.oracle_navigation_error = 1.0 / 3.0;  // not exactly representable in decimal
  s.evaluations["eval/pretrained/val_unseen"] = m;
  s.phase = PhaseProgress{"finetune", 25, {2, 17, 901}, 3, true};
  s.version = 177, s.env_steps = 123456789, s.next_task_id = 901;
  s.wall_seconds = 61.5, s.metrics_lines = 177, s.learner_seconds = 12.25, s.cpu_seconds = 99.5;
  s.actor_totals.env_steps = 999, s.actor_totals.oracle_steps = 77, s.actor_totals.groups = 5;
  s.actor_totals.probe_ends[static_cast<int>(EndReason::kStall)] = 3;
  s.actor_totals.seconds_transport = 0.125;
  s.actor_totals.rejected_samples[2] = 4;
  s.actor_totals.weights_skipped = 6;
  s.actor_last[0xfeedbeefcafe1234ull].env_steps = 640;
  s.actor_last[0xfeedbeefcafe1234ull].wall_seconds = 12.5;
  s.actor_last[7].rollouts = 3;
  return s;
}

TEST(RunStateTest, SaveThenLoadGivesBackEveryField) {
  testing::TempDir dir;
  RunStateStore store(dir.path() / "state");
  EXPECT_FALSE(store.Load().has_value());
  RunState s = Sample();
  store.Save(&s, "base", "trainer", "optimizer", "aggregate");
  EXPECT_EQ(s.sequence, 1u);
  const std::optional<RunState> back = store.Load();
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->sequence, 1u);
  // Every member over RunState's field list (and the lists it nests).
  EXPECT_TRUE(testing::SameMembers(*back, s));
  EXPECT_EQ(back->actor_last.at(0xfeedbeefcafe1234ull).env_steps, 640u);
  EXPECT_EQ(back->phase->position.index, 17u);
  const env::MeanMetrics& m = back->evaluations.at("eval/pretrained/val_unseen");
  EXPECT_EQ(m.oracle_navigation_error, 1.0 / 3.0);  // bit-exact through JSON
  EXPECT_EQ(ReadFile(store.AggregateFile(*back)), "aggregate");
  EXPECT_EQ(ReadFile(store.BaseFile(*back)), "base");
  EXPECT_EQ(ReadFile(store.TrainerFile(*back)), "trainer");
  EXPECT_EQ(ReadFile(store.OptimizerFile(*back)), "optimizer");
  EXPECT_TRUE(back->Finished("pretrain"));
  EXPECT_FALSE(back->Finished("finetune"));
}

TEST(RunStateTest, ANewSaveReplacesTheOldFilesAndBetweenPhasesHasNoTrainer) {
  testing::TempDir dir;
  RunStateStore store(dir.path() / "state");
  RunState s = Sample();
  store.Save(&s, "b1", "t1", "o1");
  const fs::path old_trainer = store.TrainerFile(s);
  s.phase.reset();
  s.finished.push_back("finetune");
  store.Save(&s, "b2", "", "");
  EXPECT_FALSE(fs::exists(old_trainer));
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path() / "state")) ++files;
  EXPECT_EQ(files, 2u);  // state.json and base-2.ckpt
  const auto back = store.Load();
  ASSERT_TRUE(back.has_value());
  EXPECT_FALSE(back->phase.has_value());
  EXPECT_EQ(ReadFile(store.BaseFile(*back)), "b2");
}

TEST(RunStateTest, BrokenStateFilesAreOneLineErrorsNamingTheFileAndKey) {
  testing::TempDir dir;
  RunStateStore store(dir.path() / "state");
  RunState s = Sample();
  store.Save(&s, "b", "t", "o");
  const fs::path json = dir.path() / "state" / "state.json";
  auto error_of = [&] {
    try {
      store.Load();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  fs::remove(store.OptimizerFile(s));
  EXPECT_NE(error_of().find("optimizer-1.bin', which is missing"), std::string::npos) << error_of();
  std::string text = ReadFile(json);
  testing::WriteText(json, text.substr(0, text.size() / 2));
  EXPECT_NE(error_of().find("state.json: not valid JSON"), std::string::npos) << error_of();
  const size_t at = text.find("\"version\"");
  ASSERT_NE(at, std::string::npos);
  testing::WriteText(json, text.substr(0, at) + "\"versio\"" + text.substr(at + 9));
  EXPECT_NE(error_of().find("state.json: missing key 'version'"), std::string::npos) << error_of();
  EXPECT_EQ(error_of().find('\n'), std::string::npos);
  // A state of another layout (here: none named) is refused as such.
  const size_t format = text.find("\"format\"");
  ASSERT_NE(format, std::string::npos);
  testing::WriteText(json, text.substr(0, format) + "\"layout\"" + text.substr(format + 8));
  EXPECT_NE(error_of().find("written by another version of budvln (state format 0, this one"),
            std::string::npos)
      << error_of();
}

// The lists state.json derives from miss no member (tests/testing/members.h).
TEST(RunStateTest, EveryMemberIsInItsFieldList) {
  EXPECT_EQ(static_cast<size_t>(ListedFields<RunState>()), testing::MemberCount<RunState>());
  EXPECT_EQ(static_cast<size_t>(ListedFields<PhaseProgress>()),
            testing::MemberCount<PhaseProgress>());
  EXPECT_EQ(static_cast<size_t>(ListedFields<TaskScheduler::Position>()),
            testing::MemberCount<TaskScheduler::Position>());
}

}  // namespace
}  // namespace budvln::learner
