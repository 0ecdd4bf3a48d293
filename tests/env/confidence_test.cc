// Path-clustered bootstrap intervals and paired comparisons
// (env/confidence.h): exact zeros for identical evaluations, the stated
// coverage on synthetic data with a known mean or difference, wider
// intervals when a path's episodes move together, and the evaluation-file
// reader's errors.
#include "env/confidence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/rng.h"
#include "testing.h"

namespace budvln::env {
namespace {

// `paths` paths of 3 episodes each; each path's success rate is drawn from
// U(0.2, 0.8) (mean 0.5). Episode e of path p uses uniform u_e: a succeeds
// when u_e < rate, b when u_e < rate + lift, so E[b - a] = lift exactly.
struct Synthetic {
  std::vector<EvaluatedEpisode> a, b;
};
Synthetic Make(Rng* rng, int paths, double lift) {
  Synthetic s;
  int64_t id = 0;
  for (int p = 0; p < paths; ++p) {
    const double rate = rng->Uniform(0.2, 0.8);
    for (int k = 0; k < 3; ++k) {
      const double u = rng->Uniform();
      EvaluatedEpisode e;
      e.episode_id = id++;
      e.path_id = 1000 + p;
      e.metrics.success = u < rate ? 1 : 0;
      e.metrics.spl = 0.8 * e.metrics.success;
      e.metrics.distance_to_goal = 5 * u;
      s.a.push_back(e);
      e.metrics.success = u < rate + lift ? 1 : 0;
      e.metrics.spl = 0.8 * e.metrics.success;
      s.b.push_back(e);
    }
  }
  return s;
}

constexpr int kSr = 2;  // index of "sr" in kReportedMetrics
static_assert(std::string_view(kReportedMetrics[kSr].name) == "sr");

TEST(Confidence, IdenticalEvaluationsDifferByExactlyZero) {
  Rng rng(1);
  const Synthetic s = Make(&rng, 40, 0.1);
  const Comparison c = ComparePaired(s.a, s.a, {});
  EXPECT_EQ(c.episodes, 120);
  EXPECT_EQ(c.paths, 40);
  for (const PairedDifference& d : c.metrics) {
    EXPECT_EQ(d.difference.mean, 0.0);
    EXPECT_EQ(d.difference.low, 0.0);
    EXPECT_EQ(d.difference.high, 0.0);
    EXPECT_EQ(d.p_value, 1.0);
  }
}

// Over many synthetic evaluations, the 95% intervals cover the true mean
// (0.5) and the true paired difference (0.1) at about the stated rate.
TEST(Confidence, IntervalsCoverTheTruthAtTheStatedRate) {
  const int datasets = 300;
  int mean_covered = 0, diff_covered = 0;
  BootstrapOptions o;
  o.resamples = 1000;
  for (int i = 0; i < datasets; ++i) {
    Rng rng = Rng::Stream(7, "synthetic evaluation", i);
    const Synthetic s = Make(&rng, 100, 0.1);
    o.seed = static_cast<uint64_t>(i) + 1;
    const Interval sr = Summarize(s.a, o).metrics[kSr];
    mean_covered += sr.low <= 0.5 && 0.5 <= sr.high;
    const Interval d = ComparePaired(s.a, s.b, o).metrics[kSr].difference;
    diff_covered += d.low <= 0.1 && 0.1 <= d.high;
  }
  const double mean_rate = double(mean_covered) / datasets;
  const double diff_rate = double(diff_covered) / datasets;
  std::printf("coverage of 95%% intervals over %d datasets: mean %.3f, paired difference %.3f\n",
              datasets, mean_rate, diff_rate);
  // Binomial spread at 300 draws: +-2.5 points; the percentile bootstrap
  // runs a little under its level with 100 clusters.
  EXPECT_GE(mean_rate, 0.90);
  EXPECT_LE(mean_rate, 0.985);
  EXPECT_GE(diff_rate, 0.90);
  EXPECT_LE(diff_rate, 0.985);
}

TEST(Confidence, AClearDifferenceHasASmallPValueAndAnIntervalAboveZero) {
  Rng rng(3);
  const Synthetic s = Make(&rng, 150, 0.2);
  const PairedDifference d = ComparePaired(s.a, s.b, {}).metrics[kSr];
  EXPECT_GT(d.difference.low, 0.0);
  EXPECT_LT(d.p_value, 0.01);
  const PairedDifference back = ComparePaired(s.b, s.a, {}).metrics[kSr];
  EXPECT_DOUBLE_EQ(back.difference.mean, -d.difference.mean);
  EXPECT_LT(back.difference.high, 0.0);
}

// When the three episodes of a path always agree, the path is one
// observation, not three: the clustered interval is wider than the one of
// the same values with every episode on a path of its own.
TEST(Confidence, EpisodesThatMoveTogetherWidenTheInterval) {
  Rng rng(4);
  std::vector<double> values;
  std::vector<int64_t> shared, own;
  for (int p = 0; p < 60; ++p) {
    const double v = rng.Bernoulli(0.4) ? 1 : 0;
    for (int k = 0; k < 3; ++k) {
      values.push_back(v);
      shared.push_back(p);
      own.push_back(static_cast<int64_t>(own.size()));
    }
  }
  const Interval clustered = ClusterBootstrap(values, shared, {});
  const Interval independent = ClusterBootstrap(values, own, {});
  EXPECT_EQ(clustered.mean, independent.mean);
  EXPECT_GT(clustered.high - clustered.low, 1.4 * (independent.high - independent.low));
}

TEST(Confidence, TheSameSeedGivesTheSameInterval) {
  Rng rng(5);
  const Synthetic s = Make(&rng, 30, 0.1);
  BootstrapOptions o;
  const Interval x = Summarize(s.a, o).metrics[kSr];
  EXPECT_EQ(x.low, Summarize(s.a, o).metrics[kSr].low);
  EXPECT_EQ(x.high, Summarize(s.a, o).metrics[kSr].high);
  EXPECT_LE(x.low, x.mean);
  EXPECT_GE(x.high, x.mean);
}

TEST(Confidence, ComparisonsNeedSharedEpisodesOnTheSamePaths) {
  Rng rng(6);
  Synthetic s = Make(&rng, 5, 0.1);
  std::vector<EvaluatedEpisode> other = s.b;
  for (auto& e : other) e.episode_id += 10000;
  EXPECT_THROW(ComparePaired(s.a, other, {}), Error);
  s.b[0].path_id = 77;
  try {
    ComparePaired(s.a, s.b, {});
    FAIL() << "a path mismatch was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode 0 is on path 1000"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(Summarize({}, {}), Error);
}

// Pooling: a path of one stratum is one cluster across pairs. Three copies
// of the same pair in one stratum (three seeds that agree on every episode)
// triple every cluster's sum and count, so the resampled means, and the
// interval, are exactly those of the single pair; in three strata the same
// values count as three times the paths and the interval narrows.
TEST(Confidence, PooledPairsDrawAPathWithItsEpisodesOfEveryPair) {
  Rng rng(8);
  const Synthetic s = Make(&rng, 60, 0.1);
  const BootstrapOptions o;
  const PairedDifference single = ComparePaired(s.a, s.b, o).metrics[kSr];
  const std::vector<EvaluationPair> one_stratum(3, {"val_unseen", s.a, s.b});
  const Comparison pooled = ComparePooled(one_stratum, o);
  EXPECT_EQ(pooled.episodes, 3 * 180);
  EXPECT_EQ(pooled.paths, 60);
  EXPECT_DOUBLE_EQ(pooled.metrics[kSr].difference.mean, single.difference.mean);
  EXPECT_DOUBLE_EQ(pooled.metrics[kSr].difference.low, single.difference.low);
  EXPECT_DOUBLE_EQ(pooled.metrics[kSr].difference.high, single.difference.high);
  EXPECT_EQ(pooled.metrics[kSr].p_value, single.p_value);
  const Interval side = Summarize(PooledSide(one_stratum, true), o).metrics[kSr];
  const Interval alone = Summarize(s.b, o).metrics[kSr];
  EXPECT_DOUBLE_EQ(side.low, alone.low);
  EXPECT_DOUBLE_EQ(side.high, alone.high);

  const std::vector<EvaluationPair> three_strata = {
      {"val_unseen", s.a, s.b}, {"test", s.a, s.b}, {"other", s.a, s.b}};
  const Comparison apart = ComparePooled(three_strata, o);
  EXPECT_EQ(apart.paths, 180);
  EXPECT_EQ(Summarize(PooledSide(three_strata, false), o).paths, 180);
  const Interval d = apart.metrics[kSr].difference;
  EXPECT_DOUBLE_EQ(d.mean, single.difference.mean);
  EXPECT_LT(d.high - d.low, 0.75 * (single.difference.high - single.difference.low));
}

TEST(Confidence, PooledComparisonsNameThePairThatIsWrong) {
  Rng rng(9);
  const Synthetic s = Make(&rng, 5, 0.1);
  std::vector<EvaluatedEpisode> other = s.b;
  for (auto& e : other) e.episode_id += 10000;
  try {
    ComparePooled({{"val_unseen", s.a, s.b}, {"test", s.a, other}}, {});
    FAIL() << "a pair without shared episodes was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("share no episode (pair 2, stratum 'test')"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ComparePooled({}, {}), Error);
}

TEST(Confidence, ReadsEvaluationFilesAndNamesWhatIsWrong) {
  testing::TempDir dir;
  const std::string good = (dir.path() / "good.jsonl").string();
  testing::WriteText(good, R"({"episode_id": 4, "trajectory_id": 9, "ne": null, "success": 0,)"
                           R"( "oracle_success": 0, "spl": 0, "ndtw": 0.25, "sdtw": 0,)"
                           R"( "path_length": 3.5, "steps": 12})"
                           "\n"
                           R"({"episode_id": 5, "trajectory_id": 9, "ne": 1.5, "success": 1,)"
                           R"( "oracle_success": 1, "spl": 0.75, "ndtw": 0.5, "sdtw": 0.5,)"
                           R"( "path_length": 4, "steps": 20})"
                           "\n");
  const auto episodes = ReadEvaluation(good);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_EQ(episodes[0].path_id, 9);
  EXPECT_TRUE(std::isinf(episodes[0].metrics.distance_to_goal));
  EXPECT_EQ(episodes[1].metrics.spl, 0.75);
  const Summary s = Summarize(episodes, {});
  EXPECT_EQ(s.paths, 1);
  EXPECT_TRUE(std::isinf(s.metrics[0].mean));  // NE with an unreachable goal
  EXPECT_EQ(s.metrics[kSr].mean, 0.5);

  const std::string old = (dir.path() / "old.jsonl").string();
  testing::WriteText(old, R"({"episode_id": 4, "ne": 1, "success": 1})"
                          "\n");
  try {
    ReadEvaluation(old);
    FAIL() << "a file without trajectory ids was read";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("old.jsonl"), std::string::npos) << what;
    EXPECT_NE(what.find("line 1"), std::string::npos) << what;
    EXPECT_NE(what.find("trajectory_id"), std::string::npos) << what;
  }
  EXPECT_THROW(ReadEvaluation((dir.path() / "missing.jsonl").string()), Error);
}

}  // namespace
}  // namespace budvln::env
