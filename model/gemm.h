// Gemm: the one matrix product every layer uses (row-major; OpenBLAS for
// products of at least 12 rows, Eigen for the thinner ones, gemm.cc).
//
// Keeping the products in a single translation unit keeps the build fast and
// gives the benchmarks one place to measure. Large products are cut into
// output tiles whose sizes depend only on (M, N, K), and the tiles run on the
// caller's Threads; each output element is computed by exactly one tile, so
// the result does not depend on the thread count. Which library computes a
// tile is a function of its shape alone. OpenBLAS is set to compute on its
// caller's thread (openblas_set_num_threads(1), once per process, at the
// first product): budvln's parallelism is the tiles'.
//
// Thread safety: a pure function of its inputs; concurrent calls must write
// disjoint outputs (OpenBLAS's pthread flavour allows calls from many
// threads at once).
#pragma once

#include <cstdint>
#include <string>

#include "model/threads.h"

namespace budvln::model {

// Sets OpenBLAS, process-wide, to compute on its caller's thread (what the
// first product does); OnnxEncoder calls it too, since OpenCV's DNN module
// runs its products through the same OpenBLAS.
void BlasSerial();

// C[M, N] = op(A) op(B) (+ C when accumulate), all row-major with leading
// dimensions lda, ldb, ldc. op(A) is A [M, K] or, with trans_a, A^T where A
// is stored [K, M]; likewise op(B) is B [K, N] or B^T of a [N, K] store.
// threads may be null (serial). T is float or double.
template <typename T>
void Gemm(const Threads* threads, bool trans_a, bool trans_b, int M, int N, int K, const T* A,
          int lda, const T* B, int ldb, T* C, int ldc, bool accumulate);

// The two libraries behind Gemm, callable one at a time (one serial product,
// untiled) for the benchmark that compares them on the policy's shapes
// (bench/model, BM_GemmLibrary) and for the tests.
enum class GemmLibrary { kEigen, kOpenBlas };
template <typename T>
void GemmOn(GemmLibrary lib, bool trans_a, bool trans_b, int M, int N, int K, const T* A, int lda,
            const T* B, int ldb, T* C, int ldc, bool accumulate);

// Shorthands for the three products of a linear layer y = x W^T:
//   forward       Y[M, N]  = X[M, K] W[N, K]^T
//   input grad    dX[M, K] = dY[M, N] W[N, K]
//   weight grad   dW[N, K] += dY[M, N]^T X[M, K]
template <typename T>
inline void GemmNT(const Threads* th, int M, int N, int K, const T* X, const T* W, T* Y,
                   bool accumulate) {
  Gemm<T>(th, false, true, M, N, K, X, K, W, K, Y, N, accumulate);
}
template <typename T>
inline void GemmNN(const Threads* th, int M, int N, int K, const T* A, const T* B, T* C,
                   bool accumulate) {
  Gemm<T>(th, false, false, M, N, K, A, K, B, N, C, N, accumulate);
}
template <typename T>
inline void GemmTN(const Threads* th, int M, int N, int K, const T* A, const T* B, T* C,
                   bool accumulate) {
  // C[M, N] += A[K, M]^T B[K, N]
  Gemm<T>(th, true, false, M, N, K, A, M, B, N, C, N, accumulate);
}

// The SIMD instruction sets Eigen was compiled for in this binary.
const char* SimdInstructionSets();

// OpenBLAS's build configuration and the kernels it chose for this CPU.
std::string BlasConfig();

}  // namespace budvln::model
