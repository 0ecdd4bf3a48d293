#include "core/rng.h"

#include <gtest/gtest.h>

#include <numeric>
#include <vector>

namespace budvln {
namespace {

TEST(RngTest, SameSeedSameNumbers) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.Next();
    EXPECT_EQ(x, b.Next());
    EXPECT_NE(x, c.Next());
  }
}

TEST(RngTest, KnownValuesArePortable) {
  // Pinned outputs: a change here changes every dataset and rollout.
  Rng r(1);
  EXPECT_EQ(r.Next(), 0xb3f2af6d0fc710c5ULL);
  EXPECT_EQ(HashName("sample"), 0xf3d802fe7a8ba4c7ULL);
}

TEST(RngTest, NamedStreamsDiffer) {
  Rng a = Rng::Stream(7, "probe", 0);
  Rng b = Rng::Stream(7, "probe", 1);
  Rng c = Rng::Stream(7, "sample", 0);
  Rng a2 = Rng::Stream(7, "probe", 0);
  const uint64_t x = a.Next();
  EXPECT_NE(x, b.Next());
  EXPECT_NE(x, c.Next());
  EXPECT_EQ(x, a2.Next());
}

TEST(RngTest, UniformIsInRangeAndRoughlyFlat) {
  Rng r(3);
  std::vector<int> bins(10, 0);
  for (int i = 0; i < 100000; ++i) {
    const double u = r.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ++bins[static_cast<int>(u * 10)];
  }
  for (int b : bins) EXPECT_NEAR(b, 10000, 500);
}

TEST(RngTest, UniformIntCoversAllValues) {
  Rng r(5);
  std::vector<int> seen(7, 0);
  for (int i = 0; i < 7000; ++i) ++seen[r.UniformInt(7)];
  for (int s : seen) EXPECT_NEAR(s, 1000, 150);
  for (int i = 0; i < 1000; ++i) {
    const int64_t v = r.UniformRange(-3, 3);
    EXPECT_GE(v, -3);
    EXPECT_LE(v, 3);
  }
}

TEST(RngTest, NormalHasUnitMoments) {
  Rng r(9);
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.02);
}

TEST(RngTest, ShuffleIsAPermutationAndDeterministic) {
  std::vector<int> a(50), b(50);
  std::iota(a.begin(), a.end(), 0);
  b = a;
  Rng r1(11), r2(11);
  r1.Shuffle(a.begin(), a.end());
  r2.Shuffle(b.begin(), b.end());
  EXPECT_EQ(a, b);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_NE(a[0] * 100 + a[1], 1);  // not the identity (fixed seed)
}

TEST(RngTest, StateSaveRestore) {
  Rng r(13);
  r.Next();
  const Rng::State s = r.state();
  const uint64_t x = r.Next();
  r.set_state(s);
  EXPECT_EQ(r.Next(), x);
}

}  // namespace
}  // namespace budvln
