// Layers of the policy: each a forward and a backward side by side, with the
// shapes of every argument. All tensors are row-major arrays owned by the
// caller; backward functions ADD their parameter gradients into the given
// accumulators (so several calls can share one gradient slab) and, unless
// said otherwise, overwrite the input gradient. A null parameter-gradient
// pointer means "frozen, do not compute". T is float or double (double builds
// serve the finite-difference gradient checks).
//
// Thread safety: pure functions of their arguments; rows are independent, so
// callers may run disjoint row ranges concurrently.
#pragma once

#include "model/threads.h"

namespace budvln::model {

// ---- Linear with an optional LoRA adapter --------------------------------
// y = x W^T + b + scale * (x A^T) B^T,   scale = alpha / rank.
template <typename T>
struct LinearParams {
  int in = 0, out = 0;
  const T* w = nullptr;       // [out, in]
  const T* b = nullptr;       // [out] or null (no bias)
  int rank = 0;               // 0: no adapter
  T scale = 0;                // alpha / rank
  const T* lora_a = nullptr;  // [rank, in]
  const T* lora_b = nullptr;  // [out, rank]
};
template <typename T>
struct LinearGrads {
  T* w = nullptr;  // [out, in]
  T* b = nullptr;  // [out]
  T* lora_a = nullptr;
  T* lora_b = nullptr;
  bool any() const { return w || b || lora_a || lora_b; }
};

// x [M, in] -> y [M, out] (overwritten, or added to when accumulate).
template <typename T>
void LinearForward(const Threads* th, const LinearParams<T>& p, int M, const T* x, T* y,
                   bool accumulate = false);
// dy [M, out] -> dx [M, in] (overwritten, or added to when accumulate).
template <typename T>
void LinearBackwardInput(const Threads* th, const LinearParams<T>& p, int M, const T* dy, T* dx,
                         bool accumulate = false);
// The input gradient's columns [first, in) only: dy [M, out] -> dx [M, in],
// whose columns before `first` are left untouched. For an input made of
// parts (x = [frame features, action embedding]) whose leading part needs no
// gradient, this skips that part's share of the product.
template <typename T>
void LinearBackwardInputFrom(const Threads* th, const LinearParams<T>& p, int first, int M,
                             const T* dy, T* dx, bool accumulate = false);
// Adds dW += dy^T x, db += sum_rows dy, and the adapter gradients.
// x [M, in], dy [M, out]. Rows may span many time steps (one big product).
template <typename T>
void LinearBackwardParams(const Threads* th, const LinearParams<T>& p, const LinearGrads<T>& g,
                          int M, const T* x, const T* dy);

// ---- Embedding -------------------------------------------------------------
// ids [M] in [0, rows) -> y [M, dim]: y[i] = table[ids[i]].
template <typename T>
void EmbeddingForward(const T* table, int dim, int M, const int* ids, T* y);
// dtable[ids[i]] += dy[i], rows added in order i = 0..M-1.
template <typename T>
void EmbeddingBackward(int dim, int M, const int* ids, const T* dy, T* dtable);

// ---- LayerNorm over the last dimension --------------------------------------
// x [M, D] -> y [M, D] = (x - mean) * rstd * gamma + beta;
// mean [M], rstd [M] are saved for the backward pass.
template <typename T>
void LayerNormForward(int M, int D, const T* x, const T* gamma, const T* beta, T* y, T* mean,
                      T* rstd);
// dy [M, D] -> dx [M, D]; dgamma, dbeta [D] accumulated (nullable).
template <typename T>
void LayerNormBackward(int M, int D, const T* x, const T* gamma, const T* mean, const T* rstd,
                       const T* dy, T* dx, T* dgamma, T* dbeta);

// ---- ReLU --------------------------------------------------------------------
// In place: x [n] -> max(x, 0).
template <typename T>
void ReluForward(int64_t n, T* x);
// dy [n] *= (y > 0), with y the forward output.
template <typename T>
void ReluBackward(int64_t n, const T* y, T* dy);

// ---- Softmax / log-softmax over one row of n ----------------------------------
// p = softmax(x / temperature); temperature > 0.
template <typename T>
void Softmax(int n, const T* x, T temperature, T* p);
template <typename T>
void LogSoftmax(int n, const T* x, T temperature, T* logp);
// Given p = softmax(x) and dp: dx = p * (dp - <p, dp>).
template <typename T>
void SoftmaxBackward(int n, const T* p, const T* dp, T* dx);
// Given logp = log_softmax(x) and dlogp: dx = dlogp - softmax(x) * sum(dlogp).
template <typename T>
void LogSoftmaxBackward(int n, const T* logp, const T* dlogp, T* dx);

// ---- Scaled dot-product attention, one query over n keys ----------------------
// q [d], keys [n, d], values [n, dv] -> p [n] = softmax(keys q / sqrt(d)),
// ctx [dv] = p^T values. n >= 1 (padding is excluded by passing only the
// first n keys).
template <typename T>
void AttentionForward(int n, int d, int dv, const T* q, const T* keys, const T* values, T* p,
                      T* ctx);
// dctx [dv] -> dq [d] (overwritten); dkeys [n, d], dvalues [n, dv] accumulated.
// scratch [n].
template <typename T>
void AttentionBackward(int n, int d, int dv, const T* q, const T* keys, const T* values, const T* p,
                       const T* dctx, T* dq, T* dkeys, T* dvalues, T* scratch);

}  // namespace budvln::model
