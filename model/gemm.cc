#include "model/gemm.h"

// GCC 12 reports false "(maybe) uninitialized" warnings inside its AVX-512
// intrinsics when Eigen's kernels are inlined (-march=native): silence them
// for this file only.
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#pragma GCC diagnostic ignored "-Wuninitialized"

#include <cblas.h>  // OpenBLAS's (the pthread flavour: cmake/BudvlnDependencies.cmake)

#include <Eigen/Core>
#include <algorithm>
#include <string>

#include "core/error.h"

namespace budvln::model {
namespace {

template <typename T>
using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using CMap = Eigen::Map<const RowMat<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using MMap = Eigen::Map<RowMat<T>, 0, Eigen::OuterStride<>>;

// Below this many multiply-adds a product runs as one serial call.
constexpr int64_t kParallelMinMacs = int64_t{1} << 18;
// Tile extents: rows are cut first (each tile keeps the whole K), columns when
// there are too few rows.
constexpr int kRowTile = 64;
constexpr int kColTile = 128;

// Which library computes a product: OpenBLAS from these extents up, Eigen
// below. On the Zen 2 host of docs/benchmarks.md (BM_GemmLibrary) OpenBLAS
// ran the policy's products at 1.11-1.46x Eigen's speed from M = 12 up
// (1.48x at 512^3), and lost below (0.95x at 8 rows, 0.90x at 4 columns,
// 0.61x for a rank-8 LoRA reduction, 0.18x for one row). The choice is a
// function of the shape alone, so a product's result still depends only on
// its shape and inputs.
constexpr int kBlasMinM = 12, kBlasMinN = 8, kBlasMinK = 24;

bool UseBlas(int M, int N, int K) { return M >= kBlasMinM && N >= kBlasMinN && K >= kBlasMinK; }

// OpenBLAS computes on its caller's thread: the parallelism is the tiles'
// (Threads), and a product's sums must not depend on a thread count. Set
// once, before the first product.
}  // namespace

void BlasSerial() {
  static const bool once = (openblas_set_num_threads(1), true);
  (void)once;
}

namespace {

void Blas(bool ta, bool tb, int M, int N, int K, const float* A, int lda, const float* B, int ldb,
          float* C, int ldc, bool acc) {
  BlasSerial();
  cblas_sgemm(CblasRowMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, M, N,
              K, 1.0f, A, lda, B, ldb, acc ? 1.0f : 0.0f, C, ldc);
}

void Blas(bool ta, bool tb, int M, int N, int K, const double* A, int lda, const double* B, int ldb,
          double* C, int ldc, bool acc) {
  BlasSerial();
  cblas_dgemm(CblasRowMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans, M, N,
              K, 1.0, A, lda, B, ldb, acc ? 1.0 : 0.0, C, ldc);
}

template <typename T>
void EigenProduct(bool ta, bool tb, int M, int N, int K, const T* A, int lda, const T* B, int ldb,
                  T* C, int ldc, bool acc) {
  MMap<T> c(C, M, N, Eigen::OuterStride<>(ldc));
  if (K == 0) {
    if (!acc) c.setZero();
    return;
  }
  // op(A) is M x K; stored as [M, K] or [K, M].
  CMap<T> a(A, ta ? K : M, ta ? M : K, Eigen::OuterStride<>(lda));
  CMap<T> b(B, tb ? N : K, tb ? K : N, Eigen::OuterStride<>(ldb));
  if (!ta && !tb) {
    if (acc)
      c.noalias() += a * b;
    else
      c.noalias() = a * b;
  } else if (!ta && tb) {
    if (acc)
      c.noalias() += a * b.transpose();
    else
      c.noalias() = a * b.transpose();
  } else if (ta && !tb) {
    if (acc)
      c.noalias() += a.transpose() * b;
    else
      c.noalias() = a.transpose() * b;
  } else {
    if (acc) {
      c.noalias() += a.transpose() * b.transpose();
    } else {
      c.noalias() = a.transpose() * b.transpose();
    }
  }
}

// The shape and strides a product needs (OpenBLAS would only print a
// message for a leading dimension shorter than its row and return).
void CheckShape(bool ta, bool tb, int M, int N, int K, int lda, int ldb, int ldc) {
  BUDVLN_CHECK(M >= 0 && N >= 0 && K >= 0) << M << " x " << N << " x " << K;
  BUDVLN_CHECK(lda >= std::max(1, ta ? M : K) && ldb >= std::max(1, tb ? K : N) &&
               ldc >= std::max(1, N))
      << "leading dimensions " << lda << ", " << ldb << ", " << ldc << " for " << M << " x " << N
      << " x " << K;
}

template <typename T>
void GemmSerial(bool ta, bool tb, int M, int N, int K, const T* A, int lda, const T* B, int ldb,
                T* C, int ldc, bool acc) {
  if (UseBlas(M, N, K)) return Blas(ta, tb, M, N, K, A, lda, B, ldb, C, ldc, acc);
  EigenProduct(ta, tb, M, N, K, A, lda, B, ldb, C, ldc, acc);
}

}  // namespace

template <typename T>
void GemmOn(GemmLibrary lib, bool ta, bool tb, int M, int N, int K, const T* A, int lda, const T* B,
            int ldb, T* C, int ldc, bool acc) {
  CheckShape(ta, tb, M, N, K, lda, ldb, ldc);
  if (M == 0 || N == 0) return;
  if (lib == GemmLibrary::kOpenBlas) return Blas(ta, tb, M, N, K, A, lda, B, ldb, C, ldc, acc);
  EigenProduct(ta, tb, M, N, K, A, lda, B, ldb, C, ldc, acc);
}

template <typename T>
void Gemm(const Threads* threads, bool ta, bool tb, int M, int N, int K, const T* A, int lda,
          const T* B, int ldb, T* C, int ldc, bool acc) {
  CheckShape(ta, tb, M, N, K, lda, ldb, ldc);
  if (M == 0 || N == 0) return;
  const int64_t macs = int64_t{M} * N * K;
  const int row_tiles = (M >= 2 * kRowTile) ? (M + kRowTile - 1) / kRowTile : 1;
  const int col_tiles = (row_tiles == 1 && N >= 2 * kColTile) ? (N + kColTile - 1) / kColTile : 1;
  if (threads == nullptr || threads->num_threads() == 1 || macs < kParallelMinMacs ||
      row_tiles * col_tiles == 1) {
    // The tiling is a function of the shape alone: serial callers compute the
    // same tiles in order, so serial and parallel results agree bitwise.
    for (int rt = 0; rt < row_tiles; ++rt) {
      for (int ct = 0; ct < col_tiles; ++ct) {
        const int r0 = rt * kRowTile, c0 = ct * kColTile;
        const int m = row_tiles == 1 ? M : std::min(kRowTile, M - r0);
        const int n = col_tiles == 1 ? N : std::min(kColTile, N - c0);
        const T* a = ta ? A + r0 : A + int64_t{r0} * lda;
        const T* b = tb ? B + int64_t{c0} * ldb : B + c0;
        GemmSerial<T>(ta, tb, m, n, K, a, lda, b, ldb, C + int64_t{r0} * ldc + c0, ldc, acc);
      }
    }
    return;
  }
  threads->For(int64_t{row_tiles} * col_tiles, [&](int64_t tile) {
    const int rt = static_cast<int>(tile / col_tiles), ct = static_cast<int>(tile % col_tiles);
    const int r0 = rt * kRowTile, c0 = ct * kColTile;
    const int m = row_tiles == 1 ? M : std::min(kRowTile, M - r0);
    const int n = col_tiles == 1 ? N : std::min(kColTile, N - c0);
    const T* a = ta ? A + r0 : A + int64_t{r0} * lda;
    const T* b = tb ? B + int64_t{c0} * ldb : B + c0;
    GemmSerial<T>(ta, tb, m, n, K, a, lda, b, ldb, C + int64_t{r0} * ldc + c0, ldc, acc);
  });
}

template void Gemm<float>(const Threads*, bool, bool, int, int, int, const float*, int,
                          const float*, int, float*, int, bool);
template void Gemm<double>(const Threads*, bool, bool, int, int, int, const double*, int,
                           const double*, int, double*, int, bool);
template void GemmOn<float>(GemmLibrary, bool, bool, int, int, int, const float*, int, const float*,
                            int, float*, int, bool);
template void GemmOn<double>(GemmLibrary, bool, bool, int, int, int, const double*, int,
                             const double*, int, double*, int, bool);

const char* SimdInstructionSets() { return Eigen::SimdInstructionSetsInUse(); }

std::string BlasConfig() {
  return std::string(openblas_get_config()) + " (kernels: " + openblas_get_corename() + ")";
}

}  // namespace budvln::model
