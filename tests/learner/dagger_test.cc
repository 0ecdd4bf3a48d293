#include "learner/dagger.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"
#include "transport/codec.h"

namespace budvln::learner {
namespace {

const RunId kRun{0x1234, 0x5678};  // the run whose rollouts the aggregates hold

Rollout DaggerRollout(uint64_t task_id, int steps) {
  Rollout r;
  r.task_id = task_id;
  r.episode_id = static_cast<int64_t>(task_id) + 100;
  r.split = "train";
  r.kind = RolloutKind::kDagger;
  Trajectory& t = r.trajectories.emplace_back();
  t.steps.resize(static_cast<size_t>(steps));
  for (auto& s : t.steps) s.label = 1;
  t.observations.kind = ObsKind::kFeatures;
  t.observations.dim = 16;
  t.observations.features.assign(static_cast<size_t>(steps) * 16, 0.25f);
  t.positions.resize(static_cast<size_t>(steps) + 1);
  return r;
}

size_t EncodedSize(const Rollout& r) {
  std::vector<uint8_t> bytes;
  transport::Encode(r, kRun, &bytes);
  return bytes.size();
}

std::vector<Rollout> Iteration(uint64_t first_id, int n) {
  std::vector<Rollout> out;
  for (int i = 0; i < n; ++i) out.push_back(DaggerRollout(first_id + i, 10));
  return out;
}

TEST(DaggerAggregate, KeepsEveryIterationWithinTheBudgetAndEvictsTheOldestFirst) {
  const size_t one = EncodedSize(DaggerRollout(1, 10));
  DaggerAggregate a(10 * one, kRun);
  a.Add(Iteration(1, 4));
  a.Add(Iteration(5, 4));
  EXPECT_EQ(a.size(), 8u);
  EXPECT_EQ(a.bytes(), 8 * one);
  EXPECT_EQ(a.evicted(), 0u);
  a.Add(Iteration(9, 4));  // 12 > 10: tasks 1 and 2 go
  EXPECT_EQ(a.size(), 10u);
  EXPECT_EQ(a.bytes(), 10 * one);
  EXPECT_EQ(a.evicted(), 2u);
  std::set<uint64_t> ids;
  for (const auto& batch : a.Epoch(7, 3)) {
    for (const Rollout& r : batch) ids.insert(r.task_id);
  }
  EXPECT_EQ(ids, (std::set<uint64_t>{3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
}

TEST(DaggerAggregate, IgnoresRolloutsThatAreNotDaggerOrEmpty) {
  DaggerAggregate a(1 << 20, kRun);
  std::vector<Rollout> in = Iteration(1, 2);
  in[0].kind = RolloutKind::kEval;
  in[1].trajectories.clear();
  a.Add(in);
  EXPECT_EQ(a.size(), 0u);
}

TEST(DaggerAggregate, AnEpochVisitsEachOnceInBatchesAndDependsOnlyOnItsSeed) {
  DaggerAggregate a(1 << 20, kRun);
  a.Add(Iteration(1, 11));
  const auto e1 = a.Epoch(42, 4);
  ASSERT_EQ(e1.size(), 3u);  // 4 + 4 + 3
  EXPECT_EQ(e1[0].size(), 4u);
  EXPECT_EQ(e1[2].size(), 3u);
  std::multiset<uint64_t> seen;
  std::vector<uint64_t> order1, order2, order3;
  for (const auto& b : e1) {
    for (const Rollout& r : b) seen.insert(r.task_id), order1.push_back(r.task_id);
  }
  EXPECT_EQ(seen.size(), 11u);
  EXPECT_EQ(std::set<uint64_t>(seen.begin(), seen.end()).size(), 11u);
  for (const auto& b : a.Epoch(42, 4)) {
    for (const Rollout& r : b) order2.push_back(r.task_id);
  }
  for (const auto& b : a.Epoch(43, 4)) {
    for (const Rollout& r : b) order3.push_back(r.task_id);
  }
  EXPECT_EQ(order1, order2);
  EXPECT_NE(order1, order3);
}

TEST(DaggerAggregate, SerializeRestoreRoundTripsAndBrokenBlobsNameTheSource) {
  const size_t one = EncodedSize(DaggerRollout(1, 10));
  DaggerAggregate a(3 * one, kRun);
  a.Add(Iteration(1, 5));
  const std::string blob = a.Serialize();
  DaggerAggregate b(3 * one, kRun);
  b.Restore(blob, "agg.bin");
  EXPECT_EQ(b.size(), a.size());
  EXPECT_EQ(b.bytes(), a.bytes());
  EXPECT_EQ(b.evicted(), 2u);
  EXPECT_EQ(b.Serialize(), blob);
  auto error_of = [&](const std::string& bad) {
    DaggerAggregate c(1 << 20, kRun);
    c.Add(Iteration(50, 1));
    try {
      c.Restore(bad, "agg.bin");
    } catch (const Error& e) {
      EXPECT_EQ(c.size(), 1u) << "a failed Restore changed the aggregate";
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(blob.substr(0, blob.size() - 5)).find("agg.bin: rollout 2 truncated"),
            std::string::npos);
  EXPECT_NE(error_of(blob + "x").find("agg.bin: 1 trailing bytes"), std::string::npos);
  std::string corrupt = blob;
  corrupt[16 + 8] ^= 0x5a;  // the first rollout's header
  EXPECT_NE(error_of(corrupt).find("agg.bin: rollout 0 is invalid"), std::string::npos);
  EXPECT_NE(error_of(blob.substr(0, 4)).find("agg.bin: truncated at byte 0"), std::string::npos);
}

}  // namespace
}  // namespace budvln::learner
