// Gemm, and each library behind it alone (GemmOn), against a plain triple
// loop in double: every transpose combination, with and without
// accumulation, with leading dimensions wider than the matrices, on shapes
// below and above the size from which Gemm hands a product to OpenBLAS
// instead of Eigen (gemm.cc), and with row tiles.
#include "model/gemm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "core/rng.h"

namespace budvln::model {
namespace {

struct Case {
  int M, N, K;
};

// op(X)[i, k] of a row-major store with leading dimension ld (X^T stored
// [K, M] when trans).
template <typename T>
T At(const std::vector<T>& x, bool trans, int ld, int i, int k) {
  return trans ? x[size_t(k) * ld + i] : x[size_t(i) * ld + k];
}

// lib: which library; none = Gemm itself (its choice by shape, its tiles).
template <typename T>
void CheckCase(const Case& c, bool ta, bool tb, bool acc, std::optional<GemmLibrary> lib, T tol) {
  Rng rng(uint64_t(c.M) * 1000003 + uint64_t(c.N) * 1009 + c.K + (ta ? 7 : 0) + (tb ? 13 : 0));
  // Stores one column wider than needed, so ld != the matrix's width.
  const int lda = (ta ? c.M : c.K) + 1, ldb = (tb ? c.K : c.N) + 1, ldc = c.N + 3;
  std::vector<T> a(size_t(ta ? c.K : c.M) * lda), b(size_t(tb ? c.N : c.K) * ldb);
  std::vector<T> y(size_t(c.M) * ldc);
  for (T& v : a) v = T(rng.Uniform(-1, 1));
  for (T& v : b) v = T(rng.Uniform(-1, 1));
  for (T& v : y) v = T(rng.Uniform(-1, 1));
  const std::vector<T> before = y;
  if (lib) {
    GemmOn<T>(*lib, ta, tb, c.M, c.N, c.K, a.data(), lda, b.data(), ldb, y.data(), ldc, acc);
  } else {
    Gemm<T>(nullptr, ta, tb, c.M, c.N, c.K, a.data(), lda, b.data(), ldb, y.data(), ldc, acc);
  }
  for (int i = 0; i < c.M; ++i) {
    for (int j = 0; j < ldc; ++j) {
      const size_t at = size_t(i) * ldc + j;
      if (j >= c.N) {
        ASSERT_EQ(y[at], before[at]) << "wrote outside C at " << i << "," << j;
        continue;
      }
      double want = acc ? double(before[at]) : 0.0;
      for (int k = 0; k < c.K; ++k) {
        want += double(At(a, ta, lda, i, k)) * double(At(b, tb, ldb, k, j));
      }
      ASSERT_NEAR(double(y[at]), want, double(tol) * std::sqrt(double(c.K) + 1))
          << c.M << "x" << c.N << "x" << c.K << " ta=" << ta << " tb=" << tb << " acc=" << acc
          << " at " << i << "," << j << " library " << (lib ? static_cast<int>(*lib) : -1);
    }
  }
}

const Case kCases[] = {
    {5, 7, 9},      // Eigen: below every threshold
    {12, 8, 24},    // OpenBLAS: the smallest shape it takes
    {11, 40, 50},   // Eigen: one row short
    {40, 33, 23},   // Eigen: K one short
    {37, 300, 64},  // OpenBLAS, one row tile, column tiles
    {150, 20, 30},  // OpenBLAS in row tiles of 64 (the last one partial)
    {64, 4, 256},   // Eigen: a four-column head
};

const std::optional<GemmLibrary> kLibraries[] = {std::nullopt, GemmLibrary::kEigen,
                                                 GemmLibrary::kOpenBlas};

TEST(GemmTest, FloatMatchesATripleLoop) {
  for (const auto& lib : kLibraries) {
    for (const Case& c : kCases) {
      for (int mode = 0; mode < 8; ++mode) {
        CheckCase<float>(c, mode & 1, mode & 2, mode & 4, lib, 2e-6f);
      }
    }
  }
}

TEST(GemmTest, DoubleMatchesATripleLoop) {
  for (const auto& lib : kLibraries) {
    for (const Case& c : kCases) {
      for (int mode = 0; mode < 8; ++mode) {
        CheckCase<double>(c, mode & 1, mode & 2, mode & 4, lib, 1e-14);
      }
    }
  }
}

TEST(GemmTest, EmptyReductionZeroesOrKeepsC) {
  std::vector<float> y = {1, 2, 3, 4, 5, 6};
  Gemm<float>(nullptr, false, false, 2, 3, 0, nullptr, 1, nullptr, 3, y.data(), 3, true);
  EXPECT_EQ(y, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  Gemm<float>(nullptr, false, false, 2, 3, 0, nullptr, 1, nullptr, 3, y.data(), 3, false);
  EXPECT_EQ(y, std::vector<float>(6, 0.f));
}

// A leading dimension shorter than its row is a programming error, caught
// before OpenBLAS (which would only print a message and return).
TEST(GemmDeathTest, AShortLeadingDimensionAborts) {
  std::vector<float> a(12), b(12), c(9);
  EXPECT_DEATH(
      Gemm<float>(nullptr, false, false, 3, 3, 4, a.data(), 3, b.data(), 3, c.data(), 3, false),
      "leading dimensions 3, 3, 3 for 3 x 3 x 4");
  EXPECT_DEATH(GemmOn<float>(GemmLibrary::kOpenBlas, false, true, 3, 3, 4, a.data(), 4, b.data(), 3,
                             c.data(), 3, false),
               "leading dimensions");
}

TEST(GemmTest, NamesItsBlas) {
  EXPECT_NE(BlasConfig().find("OpenBLAS"), std::string::npos) << BlasConfig();
}

}  // namespace
}  // namespace budvln::model
