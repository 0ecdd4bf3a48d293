#include "env/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "members.h"

namespace budvln::env {
namespace {

TEST(Metrics, DtwOfIdenticalPathsIsZeroAndNdtwOne) {
  const std::vector<Vec3d> p{{0, 0, 0}, {1, 0, 0}, {1, 0, 2}};
  EXPECT_EQ(DtwDistance(p, p), 0);
  EXPECT_EQ(Ndtw(p, p, 3.0), 1.0);
}

TEST(Metrics, DtwMatchesAHandComputedTable) {
  // d(p0,r0)=0, d(p0,r1)=2, d(p1,r0)=1, d(p1,r1)=1; the best warping is the
  // diagonal: 0 + 1.
  const std::vector<Vec3d> p{{0, 0, 0}, {1, 0, 0}};
  const std::vector<Vec3d> r{{0, 0, 0}, {2, 0, 0}};
  EXPECT_DOUBLE_EQ(DtwDistance(p, r), 1.0);
  EXPECT_DOUBLE_EQ(Ndtw(p, r, 3.0), std::exp(-1.0 / (2 * 3.0)));
  // Uses 3-D distances: a height offset counts.
  const std::vector<Vec3d> up{{0, 3, 4}};
  EXPECT_DOUBLE_EQ(DtwDistance(up, {{0, 0, 0}}), 5.0);
  // A longer agent path warps several points onto one reference point.
  const std::vector<Vec3d> slow{{0, 0, 0}, {0, 0, 0.5}, {0, 0, 1}};
  EXPECT_DOUBLE_EQ(DtwDistance(slow, {{0, 0, 0}, {0, 0, 1}}), 0.5);
  EXPECT_EQ(Ndtw({}, r, 3.0), 0);
}

MetricRules Rules() { return MetricRules{}; }

TEST(Metrics, SuccessBoundaryAndStopRequired) {
  for (const auto& [d, expect] : {std::pair{2.999, 1.0}, std::pair{3.0, 0.0}}) {
    EpisodeTracker t;
    t.Reset({0, 0, 0}, 10.0, Rules());
    t.Record({1, 0, 0}, d, /*stop=*/true, Rules());
    EXPECT_EQ(t.Compute({}, Rules()).success, expect) << d;
  }
  EpisodeTracker no_stop;
  no_stop.Reset({0, 0, 0}, 10.0, Rules());
  no_stop.Record({1, 0, 0}, 1.0, false, Rules());
  const EpisodeMetrics m = no_stop.Compute({}, Rules());
  EXPECT_EQ(m.success, 0);
  EXPECT_EQ(m.oracle_success, 1);
  EXPECT_EQ(m.spl, 0);
}

TEST(Metrics, OracleSuccessCountsTheStart) {
  EpisodeTracker t;
  t.Reset({0, 0, 0}, 2.0, Rules());
  t.Record({0, 0, 1}, 4.0, false, Rules());
  t.Record({0, 0, 2}, 5.0, true, Rules());
  const EpisodeMetrics m = t.Compute({}, Rules());
  EXPECT_EQ(m.oracle_success, 1);
  EXPECT_EQ(m.success, 0);
  EXPECT_EQ(m.oracle_navigation_error, 2.0);
  EXPECT_EQ(m.distance_to_goal, 5.0);
}

TEST(Metrics, PathLengthSplStepsAndNdtwOfATrajectory) {
  EpisodeTracker t;
  t.Reset({0, 0, 0}, 4.0, Rules());
  t.Record({0, 0, 0}, 4.0, false, Rules());  // a turn: no new position
  t.Record({3, 4, 0}, 1.0, false, Rules());  // 3-D Euclidean step of 5
  t.Record({3, 4, 3}, 0.5, true, Rules());   // 3 more, then STOP (no motion)
  const EpisodeMetrics m = t.Compute({{0, 0, 0}, {3, 4, 3}}, Rules());
  EXPECT_EQ(t.positions.size(), 3u);
  EXPECT_DOUBLE_EQ(m.path_length, 8.0);
  EXPECT_DOUBLE_EQ(m.spl, 4.0 / 8.0);
  EXPECT_EQ(m.steps_taken, 3);
  // P = (0,0,0), (3,4,0), (3,4,3); R = (0,0,0), (3,4,3): DTW = 0 + 3 + 0.
  EXPECT_DOUBLE_EQ(m.ndtw, std::exp(-3.0 / (2 * 3.0)));
  EXPECT_DOUBLE_EQ(m.sdtw, m.ndtw);
  // SPL when the agent is shorter than L* is capped at 1.
  EXPECT_EQ(Spl(true, 5.0, 2.0), 1.0);
  EXPECT_EQ(Spl(true, 0.0, 0.0), 1.0);
}

TEST(Metrics, TableKeepsRowsAndAveragesThem) {
  MetricsTable table;
  EpisodeMetrics a, b;
  a.success = 1;
  a.spl = 0.5;
  a.steps_taken = 10;
  b.success = 0;
  b.spl = 0;
  b.steps_taken = 21;
  b.distance_to_goal = 4;
  table.Add(1, a);
  table.Add(2, b);
  ASSERT_EQ(table.rows().size(), 2u);
  EXPECT_EQ(table.rows()[1].episode_id, 2);
  const MeanMetrics mean = table.Mean();
  EXPECT_EQ(mean.episodes, 2);
  EXPECT_DOUBLE_EQ(mean.success, 0.5);
  EXPECT_DOUBLE_EQ(mean.spl, 0.25);
  EXPECT_DOUBLE_EQ(mean.steps_taken, 15.5);
  EXPECT_DOUBLE_EQ(mean.distance_to_goal, 2.0);
  EXPECT_EQ(MetricsTable().Mean().episodes, 0);
}

// Mean() pairs EpisodeMetrics' list with MeanMetrics' by position: every
// mean must land in the member of the same meaning. One row of distinct
// values is its own mean.
TEST(Metrics, EachMeanIsOfItsOwnMetric) {
  EpisodeMetrics m;
  m.distance_to_goal = 1, m.success = 2, m.oracle_success = 3, m.oracle_navigation_error = 4;
  m.path_length = 5, m.spl = 6, m.ndtw = 7, m.sdtw = 8, m.steps_taken = 9;
  MetricsTable table;
  table.Add(1, m);
  const MeanMetrics mean = table.Mean();
  EXPECT_EQ(mean.distance_to_goal, 1);
  EXPECT_EQ(mean.success, 2);
  EXPECT_EQ(mean.oracle_success, 3);
  EXPECT_EQ(mean.oracle_navigation_error, 4);
  EXPECT_EQ(mean.path_length, 5);
  EXPECT_EQ(mean.spl, 6);
  EXPECT_EQ(mean.ndtw, 7);
  EXPECT_EQ(mean.sdtw, 8);
  EXPECT_EQ(mean.steps_taken, 9);
  EXPECT_EQ(static_cast<size_t>(ListedFields<MeanMetrics>()), testing::MemberCount<MeanMetrics>());
  EXPECT_EQ(ListedFields<MeanMetrics>(), ListedFields<EpisodeMetrics>() + 1);
}

}  // namespace
}  // namespace budvln::env
