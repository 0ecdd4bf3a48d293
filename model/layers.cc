#include "model/layers.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "model/gemm.h"

namespace budvln::model {

// ---- Linear ----------------------------------------------------------------

template <typename T>
void LinearForward(const Threads* th, const LinearParams<T>& p, int M, const T* x, T* y,
                   bool accumulate) {
  // y[M, out] = x[M, in] W[out, in]^T
  GemmNT<T>(th, M, p.out, p.in, x, p.w, y, accumulate);
  if (p.b) {
    for (int i = 0; i < M; ++i) {
      T* row = y + int64_t{i} * p.out;
      for (int j = 0; j < p.out; ++j) row[j] += p.b[j];
    }
  }
  if (p.rank > 0) {
    // u[M, r] = scale * x A^T;  y += u B^T
    std::vector<T> u(size_t(M) * p.rank);
    GemmNT<T>(nullptr, M, p.rank, p.in, x, p.lora_a, u.data(), false);
    for (T& v : u) v *= p.scale;
    GemmNT<T>(th, M, p.out, p.rank, u.data(), p.lora_b, y, true);
  }
}

template <typename T>
void LinearBackwardInputFrom(const Threads* th, const LinearParams<T>& p, int first, int M,
                             const T* dy, T* dx, bool accumulate) {
  BUDVLN_CHECK(first >= 0 && first <= p.in) << first << " of " << p.in;
  const int n = p.in - first;
  if (n == 0) return;
  // dx[M, first:in] = dy[M, out] W[out, first:in]
  Gemm<T>(th, false, false, M, n, p.out, dy, p.out, p.w + first, p.in, dx + first, p.in,
          accumulate);
  if (p.rank > 0) {
    // dx += scale * (dy B) A[:, first:in];  t[M, r] = dy[M, out] B[out, r]
    std::vector<T> t(size_t(M) * p.rank);
    GemmNN<T>(nullptr, M, p.rank, p.out, dy, p.lora_b, t.data(), false);
    for (T& v : t) v *= p.scale;
    Gemm<T>(th, false, false, M, n, p.rank, t.data(), p.rank, p.lora_a + first, p.in, dx + first,
            p.in, true);
  }
}

template <typename T>
void LinearBackwardInput(const Threads* th, const LinearParams<T>& p, int M, const T* dy, T* dx,
                         bool accumulate) {
  LinearBackwardInputFrom<T>(th, p, 0, M, dy, dx, accumulate);
}

template <typename T>
void LinearBackwardParams(const Threads* th, const LinearParams<T>& p, const LinearGrads<T>& g,
                          int M, const T* x, const T* dy) {
  // dW[out, in] += dy[M, out]^T x[M, in]
  if (g.w) GemmTN<T>(th, p.out, p.in, M, dy, x, g.w, true);
  if (g.b) {
    for (int i = 0; i < M; ++i) {
      const T* row = dy + int64_t{i} * p.out;
      for (int j = 0; j < p.out; ++j) g.b[j] += row[j];
    }
  }
  if (p.rank > 0 && (g.lora_a || g.lora_b)) {
    if (g.lora_b) {
      // dB[out, r] += scale * dy^T (x A^T)
      std::vector<T> u(size_t(M) * p.rank);
      GemmNT<T>(nullptr, M, p.rank, p.in, x, p.lora_a, u.data(), false);
      for (T& v : u) v *= p.scale;
      GemmTN<T>(th, p.out, p.rank, M, dy, u.data(), g.lora_b, true);
    }
    if (g.lora_a) {
      // dA[r, in] += scale * (dy B)^T x
      std::vector<T> t(size_t(M) * p.rank);
      GemmNN<T>(nullptr, M, p.rank, p.out, dy, p.lora_b, t.data(), false);
      for (T& v : t) v *= p.scale;
      GemmTN<T>(th, p.rank, p.in, M, t.data(), x, g.lora_a, true);
    }
  }
}

// ---- Embedding ---------------------------------------------------------------

template <typename T>
void EmbeddingForward(const T* table, int dim, int M, const int* ids, T* y) {
  for (int i = 0; i < M; ++i) {
    std::copy_n(table + int64_t{ids[i]} * dim, dim, y + int64_t{i} * dim);
  }
}

template <typename T>
void EmbeddingBackward(int dim, int M, const int* ids, const T* dy, T* dtable) {
  for (int i = 0; i < M; ++i) {
    T* row = dtable + int64_t{ids[i]} * dim;
    const T* g = dy + int64_t{i} * dim;
    for (int j = 0; j < dim; ++j) row[j] += g[j];
  }
}

// ---- LayerNorm -----------------------------------------------------------------

constexpr double kLayerNormEps = 1e-5;

template <typename T>
void LayerNormForward(int M, int D, const T* x, const T* gamma, const T* beta, T* y, T* mean,
                      T* rstd) {
  for (int i = 0; i < M; ++i) {
    const T* xi = x + int64_t{i} * D;
    T* yi = y + int64_t{i} * D;
    T mu = 0;
    for (int j = 0; j < D; ++j) mu += xi[j];
    mu /= D;
    T var = 0;
    for (int j = 0; j < D; ++j) var += (xi[j] - mu) * (xi[j] - mu);
    var /= D;
    const T rs = T(1) / std::sqrt(var + T(kLayerNormEps));
    for (int j = 0; j < D; ++j) yi[j] = (xi[j] - mu) * rs * gamma[j] + beta[j];
    mean[i] = mu;
    rstd[i] = rs;
  }
}

template <typename T>
void LayerNormBackward(int M, int D, const T* x, const T* gamma, const T* mean, const T* rstd,
                       const T* dy, T* dx, T* dgamma, T* dbeta) {
  for (int i = 0; i < M; ++i) {
    const T* xi = x + int64_t{i} * D;
    const T* gi = dy + int64_t{i} * D;
    T* dxi = dx + int64_t{i} * D;
    // xhat = (x - mean) rstd; dxhat = dy gamma;
    // dx = rstd (dxhat - mean(dxhat) - xhat mean(dxhat xhat))
    T m1 = 0, m2 = 0;
    for (int j = 0; j < D; ++j) {
      const T xhat = (xi[j] - mean[i]) * rstd[i];
      const T dxhat = gi[j] * gamma[j];
      m1 += dxhat;
      m2 += dxhat * xhat;
      if (dgamma) dgamma[j] += gi[j] * xhat;
      if (dbeta) dbeta[j] += gi[j];
    }
    m1 /= D;
    m2 /= D;
    for (int j = 0; j < D; ++j) {
      const T xhat = (xi[j] - mean[i]) * rstd[i];
      dxi[j] = rstd[i] * (gi[j] * gamma[j] - m1 - xhat * m2);
    }
  }
}

// ---- ReLU ------------------------------------------------------------------------

template <typename T>
void ReluForward(int64_t n, T* x) {
  for (int64_t i = 0; i < n; ++i) x[i] = x[i] > T(0) ? x[i] : T(0);
}

template <typename T>
void ReluBackward(int64_t n, const T* y, T* dy) {
  for (int64_t i = 0; i < n; ++i) dy[i] = y[i] > T(0) ? dy[i] : T(0);
}

// ---- Softmax / log-softmax --------------------------------------------------------

template <typename T>
void Softmax(int n, const T* x, T temperature, T* p) {
  BUDVLN_CHECK_GT(temperature, T(0));
  T mx = x[0];
  for (int j = 1; j < n; ++j) mx = std::max(mx, x[j]);
  T sum = 0;
  for (int j = 0; j < n; ++j) {
    p[j] = std::exp((x[j] - mx) / temperature);
    sum += p[j];
  }
  for (int j = 0; j < n; ++j) p[j] /= sum;
}

template <typename T>
void LogSoftmax(int n, const T* x, T temperature, T* logp) {
  BUDVLN_CHECK_GT(temperature, T(0));
  T mx = x[0];
  for (int j = 1; j < n; ++j) mx = std::max(mx, x[j]);
  T sum = 0;
  for (int j = 0; j < n; ++j) sum += std::exp((x[j] - mx) / temperature);
  const T lse = std::log(sum);
  for (int j = 0; j < n; ++j) logp[j] = (x[j] - mx) / temperature - lse;
}

template <typename T>
void SoftmaxBackward(int n, const T* p, const T* dp, T* dx) {
  T dot = 0;
  for (int j = 0; j < n; ++j) dot += p[j] * dp[j];
  for (int j = 0; j < n; ++j) dx[j] = p[j] * (dp[j] - dot);
}

template <typename T>
void LogSoftmaxBackward(int n, const T* logp, const T* dlogp, T* dx) {
  T sum = 0;
  for (int j = 0; j < n; ++j) sum += dlogp[j];
  for (int j = 0; j < n; ++j) dx[j] = dlogp[j] - std::exp(logp[j]) * sum;
}

// ---- Attention ------------------------------------------------------------------------

namespace {

// <a, b> as 16 partial sums in a fixed order (lane l takes elements l, l + 16,
// ...), added pairwise at the end: the compiler vectorises it without
// reassociating anything, so every path gives the same bits.
template <typename T>
T Dot(const T* a, const T* b, int n) {
  constexpr int kLanes = 16;
  T acc[kLanes] = {};
  int c = 0;
  for (; c + kLanes <= n; c += kLanes) {
    for (int l = 0; l < kLanes; ++l) acc[l] += a[c + l] * b[c + l];
  }
  for (int l = 0; c < n; ++c, ++l) acc[l] += a[c] * b[c];
  for (int width = kLanes / 2; width >= 1; width /= 2) {
    for (int l = 0; l < width; ++l) acc[l] += acc[l + width];
  }
  return acc[0];
}

}  // namespace

template <typename T>
void AttentionForward(int n, int d, int dv, const T* q, const T* keys, const T* values, T* p,
                      T* ctx) {
  BUDVLN_CHECK_GE(n, 1);
  const T inv = T(1) / std::sqrt(T(d));
  // s[j] = <keys[j], q> / sqrt(d)
  for (int j = 0; j < n; ++j) {
    p[j] = Dot(keys + int64_t{j} * d, q, d) * inv;
  }
  Softmax<T>(n, p, T(1), p);
  // ctx[dv] = sum_j p[j] values[j]
  std::fill_n(ctx, dv, T(0));
  for (int j = 0; j < n; ++j) {
    const T* v = values + int64_t{j} * dv;
    for (int c = 0; c < dv; ++c) ctx[c] += p[j] * v[c];
  }
}

template <typename T>
void AttentionBackward(int n, int d, int dv, const T* q, const T* keys, const T* values, const T* p,
                       const T* dctx, T* dq, T* dkeys, T* dvalues, T* scratch) {
  const T inv = T(1) / std::sqrt(T(d));
  // dp[j] = <dctx, values[j]>;  dvalues[j] += p[j] dctx
  for (int j = 0; j < n; ++j) {
    const T* v = values + int64_t{j} * dv;
    T* dvj = dvalues + int64_t{j} * dv;
    for (int c = 0; c < dv; ++c) dvj[c] += p[j] * dctx[c];
    scratch[j] = Dot(dctx, v, dv);
  }
  // ds = p (dp - <p, dp>), then through s = keys q / sqrt(d)
  SoftmaxBackward<T>(n, p, scratch, scratch);
  std::fill_n(dq, d, T(0));
  for (int j = 0; j < n; ++j) {
    const T g = scratch[j] * inv;
    const T* k = keys + int64_t{j} * d;
    T* dk = dkeys + int64_t{j} * d;
    for (int c = 0; c < d; ++c) {
      dq[c] += g * k[c];
      dk[c] += g * q[c];
    }
  }
}

// The argument is a type, which cannot be parenthesised.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define BUDVLN_INSTANTIATE_LAYERS(T)                                                               \
  template void LinearForward<T>(const Threads*, const LinearParams<T>&, int, const T*, T*, bool); \
  template void LinearBackwardInput<T>(const Threads*, const LinearParams<T>&, int, const T*, T*,  \
                                       bool);                                                      \
  template void LinearBackwardInputFrom<T>(const Threads*, const LinearParams<T>&, int, int,       \
                                           const T*, T*, bool);                                    \
  template void LinearBackwardParams<T>(const Threads*, const LinearParams<T>&,                    \
                                        const LinearGrads<T>&, int, const T*, const T*);           \
  template void EmbeddingForward<T>(const T*, int, int, const int*, T*);                           \
  template void EmbeddingBackward<T>(int, int, const int*, const T*, T*);                          \
  template void LayerNormForward<T>(int, int, const T*, const T*, const T*, T*, T*, T*);           \
  template void LayerNormBackward<T>(int, int, const T*, const T*, const T*, const T*, const T*,   \
                                     T*, T*, T*);                                                  \
  template void ReluForward<T>(int64_t, T*);                                                       \
  template void ReluBackward<T>(int64_t, const T*, T*);                                            \
  template void Softmax<T>(int, const T*, T, T*);                                                  \
  template void LogSoftmax<T>(int, const T*, T, T*);                                               \
  template void SoftmaxBackward<T>(int, const T*, const T*, T*);                                   \
  template void LogSoftmaxBackward<T>(int, const T*, const T*, T*);                                \
  template void AttentionForward<T>(int, int, int, const T*, const T*, const T*, T*, T*);          \
  template void AttentionBackward<T>(int, int, int, const T*, const T*, const T*, const T*,        \
                                     const T*, T*, T*, T*, T*);

// NOLINTEND(bugprone-macro-parentheses)

BUDVLN_INSTANTIATE_LAYERS(float)
BUDVLN_INSTANTIATE_LAYERS(double)

}  // namespace budvln::model
