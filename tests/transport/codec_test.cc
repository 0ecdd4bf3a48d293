// The wire codec: every record kind round-trips bit-exactly, and every kind of
// malformed input is rejected with its reason, never a crash.
#include "transport/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "sample_records.h"

namespace budvln::transport {
namespace {

using testing::MakeRollout;
using testing::Same;

template <typename R>
void ExpectRoundTrip(const R& r) {
  std::vector<uint8_t> bytes, again;
  Encode(r, testing::kTestRun, &bytes);
  R back;
  ASSERT_EQ(Decode(bytes, &back), std::nullopt);
  EXPECT_TRUE(Same(r, back));
  Encode(back, testing::kTestRun, &again);
  EXPECT_EQ(bytes, again);
  EXPECT_EQ(PeekTopic(bytes), TopicOf<R>::kTopic);
}

TEST(Codec, EveryRecordKindRoundTrips) {
  Rng rng(1);
  ExpectRoundTrip(testing::MakeTask(&rng));
  ExpectRoundTrip(MakeRollout(&rng, ObsKind::kPixels, 4, 60));
  ExpectRoundTrip(MakeRollout(&rng, ObsKind::kFeatures, 1, 30));
  ExpectRoundTrip(MakeRollout(&rng, ObsKind::kNone, 2, 5));
  ExpectRoundTrip(testing::MakeDepthRollout(&rng, /*rgb=*/true, 2, 7, 16));
  ExpectRoundTrip(testing::MakeDepthRollout(&rng, /*rgb=*/false, 1, 9, 16));
  ExpectRoundTrip(Rollout{});
  ExpectRoundTrip(testing::MakeWeights(&rng, 1000, 7));
  ExpectRoundTrip(testing::MakeStatus(&rng));
  ExpectRoundTrip(testing::MakeControl(&rng));
}

// The header carries the run: Decode and PeekRun read it back; a zero run id
// is malformed; PeekRun needs this build's magic and version.
TEST(Codec, TheRunIdTravelsInTheHeader) {
  Rng rng(6);
  std::vector<uint8_t> bytes;
  Encode(testing::MakeControl(&rng), testing::kOtherRun, &bytes);
  Control c;
  RunId run;
  ASSERT_EQ(Decode(bytes, &c, &run), std::nullopt);
  EXPECT_EQ(run, testing::kOtherRun);
  EXPECT_EQ(PeekRun(bytes), testing::kOtherRun);
  auto zero = bytes;
  std::fill(zero.begin() + 8, zero.begin() + 24, uint8_t{0});
  EXPECT_EQ(Decode(zero, &c), RejectReason::kBadHeader);
  EXPECT_EQ(PeekRun(zero), RunId{});
  auto half = bytes;  // only the low half zero: a valid id
  std::fill(half.begin() + 16, half.begin() + 24, uint8_t{0});
  ASSERT_EQ(Decode(half, &c, &run), std::nullopt);
  EXPECT_EQ(run, (RunId{testing::kOtherRun.hi, 0}));
  auto old = bytes;
  old[4] = 4;  // the schema before run ids
  EXPECT_EQ(PeekRun(old), std::nullopt);
  EXPECT_EQ(PeekRun(std::span(bytes.data(), kWireHeaderBytes - 1)), std::nullopt);
}

TEST(Codec, PixelTrajectoryIsCompact) {
  Rng rng(2);
  const Rollout r = MakeRollout(&rng, ObsKind::kPixels, 1, 60);
  std::vector<uint8_t> bytes;
  Encode(r, testing::kTestRun, &bytes);
  const size_t pixels = 60 * 64 * 64 * 3;  // 737,280
  EXPECT_GE(bytes.size(), pixels);
  // 35 B of step columns and 12 B of position per step, plus fixed fields.
  EXPECT_LT(bytes.size(), pixels + 61 * (35 + 12) + 256);
}

TEST(Codec, EveryTruncationIsRejected) {
  Rng rng(3);
  std::vector<uint8_t> bytes;
  Encode(MakeRollout(&rng, ObsKind::kFeatures, 2, 3, 0, 4), testing::kTestRun, &bytes);
  for (size_t n = 0; n < bytes.size(); ++n) {
    Rollout out;
    const auto why = Decode(std::span(bytes.data(), n), &out);
    ASSERT_TRUE(why.has_value()) << "prefix of " << n << " bytes accepted";
    EXPECT_EQ(*why, RejectReason::kTruncated) << n;
  }
}

TEST(Codec, RejectsWithTheRightReason) {
  Rng rng(4);
  std::vector<uint8_t> good;
  Encode(testing::MakeWeights(&rng, 16, 1), testing::kTestRun, &good);
  Weights w;

  auto bad = good;
  bad[4] = 9;  // schema version
  EXPECT_EQ(Decode(bad, &w), RejectReason::kWrongVersion);
  bad = good;
  bad[0] ^= 0xFF;  // magic
  EXPECT_EQ(Decode(bad, &w), RejectReason::kBadHeader);
  bad = good;
  bad[6] = static_cast<uint8_t>(Topic::kTasks);  // another topic's record
  EXPECT_EQ(Decode(bad, &w), RejectReason::kBadHeader);
  bad = good;
  bad[7] = 0xFF;  // the reserved byte (found by fuzz/records_fuzz.cc: it was ignored,
  EXPECT_EQ(Decode(bad, &w), RejectReason::kBadHeader);  // so two encodings decoded alike)
  bad = good;
  bad.push_back(0);
  EXPECT_EQ(Decode(bad, &w), RejectReason::kOversized);
  bad = good;
  const float nan = std::nanf("");
  std::memcpy(bad.data() + bad.size() - 4, &nan, 4);
  EXPECT_EQ(Decode(bad, &w), RejectReason::kNonFinite);
  bad = good;
  const uint32_t huge = 0xFFFFFFF0u;  // parameter count far beyond the bytes present
  std::memcpy(bad.data() + kWireHeaderBytes + 24, &huge, 4);  // after version, hash, time
  EXPECT_EQ(Decode(bad, &w), RejectReason::kTruncated);
}

TEST(Codec, RejectsBadRolloutContents) {
  Rng rng(5);
  const Rollout base = MakeRollout(&rng, ObsKind::kPixels, 1, 4, 8);
  std::vector<uint8_t> bytes;
  Rollout out;

  Rollout r = base;
  r.trajectories[0].steps[1].logprobs[2] = std::nanf("");
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kNonFinite);

  r = base;
  r.trajectories[0].steps[0].logprobs[0] = -INFINITY;  // an impossible action is fine
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), std::nullopt);

  r = base;
  r.trajectories[0].steps[2].action = static_cast<Action>(7);
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kBadEnum);

  r = base;
  r.trajectories[0].observations.pixels.pop_back();  // 4 x 8 x 8 x 3 - 1 bytes
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kShapeMismatch);

  // Depth: a plane per step, or none; and a step must carry RGB or depth.
  const Rollout rgbd = testing::MakeDepthRollout(&rng, /*rgb=*/true, 1, 4, 8);
  r = rgbd;
  r.trajectories[0].observations.depth.pop_back();
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kShapeMismatch);
  r = rgbd;
  r.trajectories[0].observations.pixels.clear();  // depth alone: fine
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), std::nullopt);
  r.trajectories[0].observations.depth.clear();  // neither
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kShapeMismatch);
  r = MakeRollout(&rng, ObsKind::kFeatures, 1, 4, 0, 8);
  r.trajectories[0].observations.depth.assign(4, 1);  // features carry no frames
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kShapeMismatch);

  r = base;
  r.trajectories[0].positions.pop_back();
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kShapeMismatch);

  r = base;
  r.prefix_length = 2;  // only rectification rollouts have a prefix
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kShapeMismatch);
  r.kind = RolloutKind::kRectification;
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), std::nullopt);

  r = base;
  r.trajectories.resize(WireLimits::kMaxTrajectories + 1);
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kOversized);

  r = base;
  r.trajectories[0].metrics.distance_to_goal = INFINITY;  // unreachable goal: allowed
  r.trajectories[0].metrics.spl = INFINITY;               // not a distance: rejected
  Encode(r, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &out), RejectReason::kNonFinite);
}

TEST(Codec, RandomCorruptionNeverCrashes) {
  Rng rng(6);
  std::vector<uint8_t> good;
  Encode(MakeRollout(&rng, ObsKind::kFeatures, 2, 6, 0, 8), testing::kTestRun, &good);
  int rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    auto bad = good;
    const int flips = 1 + static_cast<int>(rng.UniformInt(4));
    for (int f = 0; f < flips; ++f) bad[rng.UniformInt(bad.size())] ^= 1u << rng.UniformInt(8);
    Rollout out;
    rejected += Decode(bad, &out).has_value();
  }
  // Most flips land in unchecked payload bits (features, poses); many do not.
  EXPECT_GT(rejected, 100);
}

TEST(Codec, TaskAndControlValidation) {
  Rng rng(7);
  std::vector<uint8_t> bytes;
  Task t = testing::MakeTask(&rng);
  t.dagger_beta = 1.5f;
  Encode(t, testing::kTestRun, &bytes);
  Task tout;
  EXPECT_EQ(Decode(bytes, &tout), RejectReason::kNonFinite);
  t.dagger_beta = 0.5f;
  t.protocol = static_cast<Protocol>(9);
  Encode(t, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &tout), RejectReason::kBadEnum);
  t.protocol = Protocol::kDagger;
  t.expert = static_cast<Expert>(kNumExperts);
  Encode(t, testing::kTestRun, &bytes);
  EXPECT_EQ(Decode(bytes, &tout), RejectReason::kBadEnum);

  Control c = testing::MakeControl(&rng);
  c.command = static_cast<ControlCommand>(kNumControlCommands);
  Encode(c, testing::kTestRun, &bytes);
  Control cout;
  EXPECT_EQ(Decode(bytes, &cout), RejectReason::kBadEnum);
  EXPECT_EQ(RejectReasonName(RejectReason::kBadPolicyVersion), "bad_policy_version");
}

}  // namespace
}  // namespace budvln::transport
