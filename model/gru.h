// GRU (PyTorch's gate convention) as a cell, a sequence with backprop through
// time, and a bidirectional sequence.
//
//   r  = sigmoid(W_ir x + b_ir + W_hr h + b_hr)
//   z  = sigmoid(W_iz x + b_iz + W_hz h + b_hz)
//   n  = tanh(W_in x + b_in + r * (W_hn h + b_hn))
//   h' = (1 - z) * n + z * h
//
// The input and hidden projections are LinearParams (so LoRA adapters can sit
// on either). Sequences are time-major: x [T, M, in], h [T, M, H]. Each step
// is computed by exactly the code of GruStepForward with M rows, so running a
// sequence equals calling the step T times (bitwise, for the same M).
//
// Thread safety: the functions write only their outputs, the given cache and
// the call's buffers of the given Workspace (workspace.h: the backward passes
// use ws->caller(), so a Workspace serves one of them at a time).
#pragma once

#include <vector>

#include "model/layers.h"
#include "model/workspace.h"

namespace budvln::model {

template <typename T>
struct GruParams {
  int in = 0, hidden = 0;
  LinearParams<T> ih;  // in -> 3H, rows [r; z; n]
  LinearParams<T> hh;  // H -> 3H
};
template <typename T>
struct GruGrads {
  LinearGrads<T> ih, hh;
};

// One step for M rows: x [M, in], h_prev [M, H] -> h [M, H].
// gates [M, 4H] receives [r, z, n, W_hn h + b_hn] for the backward pass;
// scratch [M, 6H].
template <typename T>
void GruStepForward(const Threads* th, const GruParams<T>& p, int M, const T* x, const T* h_prev,
                    T* h, T* gates, T* scratch);

// Backward of one step: dh [M, H] (gradient of h) -> dgi, dgh [M, 3H] (of the
// input and hidden pre-activations, overwritten) and dh_prev [M, H]
// (overwritten; includes the path through W_hh).
template <typename T>
void GruStepBackward(const Threads* th, const GruParams<T>& p, int M, const T* h_prev,
                     const T* gates, const T* dh, T* dgi, T* dgh, T* dh_prev);

// What a sequence forward keeps for its backward pass.
template <typename T>
struct GruCache {
  std::vector<T> gates;    // [T, M, 4H]
  std::vector<T> scratch;  // [M, 6H]
};

// x [T, M, in], h0 [M, H] (null = zeros) -> hs [T, M, H]. With reverse the
// sequence is consumed from t = T-1 down to 0 (hs[t] is the state after
// reading x[t]).
template <typename T>
void GruSequenceForward(const Threads* th, const GruParams<T>& p, int T_len, int M, const T* x,
                        const T* h0, T* hs, GruCache<T>* cache, bool reverse = false);

// dhs [T, M, H]: gradient of every output state. Accumulates parameter
// gradients into g; writes dx [T, M, in] (null to skip) in its columns
// [dx_first, in) (the others are left as they are: an input part that needs
// no gradient costs nothing) and dh0 [M, H] (null to skip).
template <typename T>
void GruSequenceBackward(const Threads* th, Workspace<T>* ws, const GruParams<T>& p,
                         const GruGrads<T>& g, int T_len, int M, const T* x, const T* h0,
                         const T* hs, const GruCache<T>& cache, const T* dhs, T* dx, T* dh0,
                         bool reverse = false, int dx_first = 0);

// Bidirectional GRU over one sequence of n tokens, batch 1: x [n, in] ->
// y [n, 2H] = [forward state, backward state] per position.
template <typename T>
struct BiGruCache {
  std::vector<T> hf, hb;  // [n, H]
  GruCache<T> cf, cb;
};
template <typename T>
void BiGruForward(const Threads* th, const GruParams<T>& fwd, const GruParams<T>& bwd, int n,
                  const T* x, T* y, BiGruCache<T>* cache);
// dy [n, 2H] -> dx [n, in] (overwritten; null to skip); parameter gradients
// accumulated.
template <typename T>
void BiGruBackward(const Threads* th, Workspace<T>* ws, const GruParams<T>& fwd,
                   const GruParams<T>& bwd, const GruGrads<T>& gf, const GruGrads<T>& gb, int n,
                   const T* x, const BiGruCache<T>& cache, const T* dy, T* dx);

}  // namespace budvln::model
