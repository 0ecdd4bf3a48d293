#include "learner/rollout_inbox.h"

#include <gtest/gtest.h>

#include <string>

#include "task_answers.h"

namespace budvln::learner {
namespace {

using std::chrono::seconds;

using testing::FeatureTrajectory;

class InboxTest : public ::testing::Test {
 protected:
  InboxTest()
      : cfg_(Config()),
        scheduler_("train", {10, 11, 12, 13}, 1, seconds(60)),
        inbox_(cfg_, &scheduler_) {
    Task how;
    how.protocol = Protocol::kGro;
    how.observations = ObsKind::kFeatures;  // what the answers carry
    tasks_ = scheduler_.Issue(how, 4, TaskScheduler::Clock::now());
  }
  static InboxConfig Config() {
    InboxConfig c;
    c.feature_dim = 8;  // FeatureTrajectory's
    c.frame_height = 6;
    c.frame_width = 4;
    return c;
  }

  Rollout Group(const Task& t, uint64_t version) { return testing::GroupAnswer(t, version); }

  Rollout Rect(const Task& t, uint64_t version, int prefix) {
    Rollout r = Group(t, version);
    r.kind = RolloutKind::kRectification;
    r.trajectories.assign(1, FeatureTrajectory(6, false));
    r.prefix_length = prefix;
    for (int s = prefix; s < 6; ++s) r.trajectories[0].steps[static_cast<size_t>(s)].label = 2;
    return r;
  }

  InboxConfig cfg_;
  TaskScheduler scheduler_;
  RolloutInbox inbox_;
  std::vector<Task> tasks_;
};

TEST_F(InboxTest, AcceptsOnceThenDuplicate) {
  EXPECT_EQ(inbox_.Offer(Group(tasks_[0], 3), 3), Verdict::kAccepted);
  EXPECT_EQ(inbox_.Offer(Group(tasks_[0], 3), 3), Verdict::kDuplicate);
  EXPECT_EQ(inbox_.count(Verdict::kAccepted), 1u);
  EXPECT_EQ(inbox_.count(Verdict::kDuplicate), 1u);
  EXPECT_EQ(scheduler_.outstanding(), 3u);
}

TEST_F(InboxTest, StaleRolloutsAreDroppedAndTheTaskStaysOutstanding) {
  EXPECT_EQ(inbox_.Offer(Group(tasks_[1], 1), 3), Verdict::kStale);  // lag 2
  EXPECT_EQ(inbox_.Offer(Group(tasks_[1], 4), 3), Verdict::kStale);  // from the future
  EXPECT_NE(scheduler_.Find(tasks_[1].task_id), nullptr);
  EXPECT_EQ(inbox_.Offer(Group(tasks_[1], 2), 3), Verdict::kAccepted);  // lag 1
}

TEST_F(InboxTest, UnknownTask) {
  Rollout r = Group(tasks_[0], 0);
  r.task_id = 12345;
  EXPECT_EQ(inbox_.Offer(r, 0), Verdict::kUnknownTask);
}

TEST_F(InboxTest, MalformedRolloutsNameTheProblem) {
  std::string why;
  Rollout wrong_episode = Group(tasks_[0], 0);
  wrong_episode.episode_id = 99;
  EXPECT_EQ(inbox_.Offer(wrong_episode, 0, &why), Verdict::kMalformed);
  EXPECT_NE(why.find("episode"), std::string::npos) << why;

  Rollout small_group = Group(tasks_[0], 0);
  small_group.trajectories.pop_back();
  EXPECT_EQ(inbox_.Offer(small_group, 0, &why), Verdict::kMalformed);
  EXPECT_NE(why.find("3 trajectories, expected 4"), std::string::npos) << why;

  Rollout demo = Group(tasks_[0], 0);
  demo.kind = RolloutKind::kDemo;
  EXPECT_EQ(inbox_.Offer(demo, 0, &why), Verdict::kMalformed);

  Rollout bad_prefix = Rect(tasks_[0], 0, 6);
  EXPECT_EQ(inbox_.Offer(bad_prefix, 0, &why), Verdict::kMalformed);
  EXPECT_NE(why.find("prefix_length"), std::string::npos) << why;

  Rollout unlabelled = Rect(tasks_[0], 0, 2);
  unlabelled.trajectories[0].steps[4].label = Step::kNoLabel;
  EXPECT_EQ(inbox_.Offer(unlabelled, 0, &why), Verdict::kMalformed);
  EXPECT_NE(why.find("step 4: missing expert label"), std::string::npos) << why;

  Rollout short_obs = Group(tasks_[0], 0);
  short_obs.trajectories[2].observations.features.pop_back();
  EXPECT_EQ(inbox_.Offer(short_obs, 0, &why), Verdict::kMalformed);

  // Observations the model cannot take, or of another kind than asked.
  Rollout wide = Group(tasks_[0], 0);
  for (auto& t : wide.trajectories) {
    t.observations.dim = 4;
    t.observations.features.resize(t.steps.size() * 4);
  }
  EXPECT_EQ(inbox_.Offer(wide, 0, &why), Verdict::kMalformed);
  EXPECT_NE(why.find("4 features per step, the model takes 8"), std::string::npos) << why;
  Rollout frames = Group(tasks_[0], 0);
  for (auto& t : frames.trajectories) {
    t.observations = Observations{ObsKind::kPixels, 6, 4, 0, {}, {}};
    t.observations.pixels.assign(t.steps.size() * 6 * 4 * 3, 9);
  }
  EXPECT_EQ(inbox_.Offer(frames, 0, &why), Verdict::kMalformed);
  EXPECT_NE(why.find("observations of kind 1 where the task asked for 2"), std::string::npos)
      << why;

  EXPECT_EQ(inbox_.count(Verdict::kMalformed), 8u);
  // None of it consumed the task: a good answer is still accepted.
  EXPECT_EQ(inbox_.Offer(Rect(tasks_[0], 0, 2), 0), Verdict::kAccepted);
}

TEST(CheckRolloutShapeTest, FramesMustHaveTheModelsSizeAndChannels) {
  Task task;
  task.protocol = Protocol::kGro;
  task.group_size = 1;
  task.observations = ObsKind::kPixels;
  Rollout r = testing::GroupAnswer(task, 0);
  Observations& o = r.trajectories[0].observations;
  o = Observations{ObsKind::kPixels, 6, 4, 0, {}, {}};
  o.pixels.assign(r.trajectories[0].steps.size() * 6 * 4 * 3, 9);
  InboxConfig cfg;
  EXPECT_EQ(CheckRolloutShape(r, task, cfg), "");  // sizes unknown: not checked
  cfg.frame_height = 6;
  cfg.frame_width = 4;
  EXPECT_EQ(CheckRolloutShape(r, task, cfg), "");
  cfg.frame_width = 5;
  EXPECT_EQ(CheckRolloutShape(r, task, cfg), "trajectory 0: frames of 6x4, the model takes 6x5");
  // The channels the model sees (model.inputs): RGB alone here.
  cfg.frame_width = 4;
  const size_t steps = r.trajectories[0].steps.size();
  o.depth.assign(steps * 6 * 4, 7);
  EXPECT_EQ(CheckRolloutShape(r, task, cfg),
            "trajectory 0: frames of RGB and depth, the model sees RGB only");
  cfg.frame_depth = true;
  EXPECT_EQ(CheckRolloutShape(r, task, cfg), "");
  cfg.frame_rgb = false;
  EXPECT_EQ(CheckRolloutShape(r, task, cfg),
            "trajectory 0: frames of RGB and depth, the model sees depth only");
  o.pixels.clear();
  EXPECT_EQ(CheckRolloutShape(r, task, cfg), "");
  o.depth.pop_back();
  EXPECT_EQ(CheckRolloutShape(r, task, cfg),
            "trajectory 0: observations do not match its " + std::to_string(steps) + " steps");
}

TEST(KindFitsProtocolTest, RoutingIsExclusivePerProtocol) {
  EXPECT_TRUE(KindFitsProtocol(RolloutKind::kGroup, Protocol::kGro));
  EXPECT_TRUE(KindFitsProtocol(RolloutKind::kRectification, Protocol::kGro));
  EXPECT_FALSE(KindFitsProtocol(RolloutKind::kDagger, Protocol::kGro));
  EXPECT_TRUE(KindFitsProtocol(RolloutKind::kDemo, Protocol::kDemo));
  EXPECT_FALSE(KindFitsProtocol(RolloutKind::kEval, Protocol::kDemo));
}

}  // namespace
}  // namespace budvln::learner
