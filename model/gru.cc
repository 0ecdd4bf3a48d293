#include "model/gru.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "model/vmath.h"

namespace budvln::model {
template <typename T>
void GruStepForward(const Threads* th, const GruParams<T>& p, int M, const T* x, const T* h_prev,
                    T* h, T* gates, T* scratch) {
  const int H = p.hidden;
  // gi [M, 3H] = x W_ih^T + b_ih and gh [M, 3H] = h_prev W_hh^T + b_hh, both
  // in the caller's scratch (not thread-local: the products may wait on
  // other tasks, and a task stolen meanwhile could run this function too).
  T* gi = scratch;
  T* gh = scratch + int64_t{M} * 3 * H;
  LinearForward<T>(th, p.ih, M, x, gi);
  LinearForward<T>(th, p.hh, M, h_prev, gh);
  // Per row, gates [r | z | n | W_hn h + b_hn]: the activations run over
  // whole arrays (vmath.h: vectorised, the same bits for any M).
  for (int i = 0; i < M; ++i) {
    const T* a = gi + int64_t{i} * 3 * H;
    const T* b = gh + int64_t{i} * 3 * H;
    const T* hp = h_prev + int64_t{i} * H;
    T* g = gates + int64_t{i} * 4 * H;
    T* hi = h + int64_t{i} * H;
    for (int j = 0; j < 2 * H; ++j) g[j] = a[j] + b[j];
    SigmoidInPlace(g, 2 * H);
    for (int j = 0; j < H; ++j) {
      g[3 * H + j] = b[2 * H + j];
      g[2 * H + j] = a[2 * H + j] + g[j] * b[2 * H + j];
    }
    TanhInPlace(g + 2 * H, H);
    for (int j = 0; j < H; ++j) {
      const T z = g[H + j], n = g[2 * H + j];
      hi[j] = (T(1) - z) * n + z * hp[j];
    }
  }
}

template <typename T>
void GruStepBackward(const Threads* th, const GruParams<T>& p, int M, const T* h_prev,
                     const T* gates, const T* dh, T* dgi, T* dgh, T* dh_prev) {
  const int H = p.hidden;
  for (int i = 0; i < M; ++i) {
    const T* g = gates + int64_t{i} * 4 * H;
    const T* hp = h_prev + int64_t{i} * H;
    const T* d = dh + int64_t{i} * H;
    T* di = dgi + int64_t{i} * 3 * H;
    T* dg = dgh + int64_t{i} * 3 * H;
    T* dp = dh_prev + int64_t{i} * H;
    for (int j = 0; j < H; ++j) {
      const T r = g[j], z = g[H + j], n = g[2 * H + j], ghn = g[3 * H + j];
      // h' = (1 - z) n + z h
      const T dn = d[j] * (T(1) - z);
      const T dz = d[j] * (hp[j] - n);
      const T dn_pre = dn * (T(1) - n * n);
      const T dr_pre = dn_pre * ghn * r * (T(1) - r);
      const T dz_pre = dz * z * (T(1) - z);
      di[j] = dr_pre;
      di[H + j] = dz_pre;
      di[2 * H + j] = dn_pre;
      dg[j] = dr_pre;
      dg[H + j] = dz_pre;
      dg[2 * H + j] = dn_pre * r;
      dp[j] = d[j] * z;
    }
  }
  // dh_prev += dgh W_hh
  LinearBackwardInput<T>(th, p.hh, M, dgh, dh_prev, /*accumulate=*/true);
}

template <typename T>
void GruSequenceForward(const Threads* th, const GruParams<T>& p, int T_len, int M, const T* x,
                        const T* h0, T* hs, GruCache<T>* cache, bool reverse) {
  const int H = p.hidden;
  cache->gates.resize(size_t(T_len) * M * 4 * H);
  cache->scratch.resize(size_t(M) * 6 * H);
  std::vector<T> zeros;
  if (!h0) {
    zeros.assign(size_t(M) * H, T(0));
    h0 = zeros.data();
  }
  const T* prev = h0;
  for (int s = 0; s < T_len; ++s) {
    const int t = reverse ? T_len - 1 - s : s;
    T* ht = hs + int64_t{t} * M * H;
    GruStepForward<T>(th, p, M, x + int64_t{t} * M * p.in, prev, ht,
                      cache->gates.data() + int64_t{t} * M * 4 * H, cache->scratch.data());
    prev = ht;
  }
}

template <typename T>
void GruSequenceBackward(const Threads* th, Workspace<T>* ws, const GruParams<T>& p,
                         const GruGrads<T>& g, int T_len, int M, const T* x, const T* h0,
                         const T* hs, const GruCache<T>& cache, const T* dhs, T* dx, T* dh0,
                         bool reverse, int dx_first) {
  const int H = p.hidden;
  const int64_t rows = int64_t{T_len} * M;
  // The call's grow-only buffers: steady-state calls do not allocate (fresh
  // large allocations cost page faults that dominate otherwise).
  typename Workspace<T>::Buffers& buf = ws->caller();
  T* dgi = buf.Get(Role::kGruGateGradIn, rows * 3 * H);
  T* dgh = buf.Get(Role::kGruGateGradHidden, rows * 3 * H);
  T* prev_all = buf.Get(Role::kGruPrevious, rows * H);
  // prev_all[t] = the state before reading x[t].
  for (int s = 0; s < T_len; ++s) {
    const int t = reverse ? T_len - 1 - s : s;
    T* dst = prev_all + int64_t{t} * M * H;
    if (s == 0) {
      if (h0) {
        std::copy_n(h0, size_t(M) * H, dst);
      } else {
        std::fill_n(dst, size_t(M) * H, T(0));
      }
    } else {
      const int tp = reverse ? t + 1 : t - 1;
      std::copy_n(hs + int64_t{tp} * M * H, size_t(M) * H, dst);
    }
  }
  T* dh = buf.Get(Role::kGruStateGrad, size_t(M) * H);
  T* dprev = buf.Get(Role::kGruStateGradPrev, size_t(M) * H);
  std::fill_n(dh, size_t(M) * H, T(0));
  for (int s = T_len - 1; s >= 0; --s) {
    const int t = reverse ? T_len - 1 - s : s;
    const T* dht = dhs + int64_t{t} * M * H;
    for (int64_t j = 0; j < int64_t{M} * H; ++j) dh[j] += dht[j];
    GruStepBackward<T>(th, p, M, prev_all + int64_t{t} * M * H,
                       cache.gates.data() + int64_t{t} * M * 4 * H, dh,
                       dgi + int64_t{t} * M * 3 * H, dgh + int64_t{t} * M * 3 * H, dprev);
    std::swap(dh, dprev);
  }
  if (dh0) std::copy_n(dh, size_t(M) * H, dh0);
  // Parameter gradients over all steps at once (one product each).
  LinearBackwardParams<T>(th, p.ih, g.ih, static_cast<int>(rows), x, dgi);
  LinearBackwardParams<T>(th, p.hh, g.hh, static_cast<int>(rows), prev_all, dgh);
  if (dx) LinearBackwardInputFrom<T>(th, p.ih, dx_first, static_cast<int>(rows), dgi, dx);
}

template <typename T>
void BiGruForward(const Threads* th, const GruParams<T>& fwd, const GruParams<T>& bwd, int n,
                  const T* x, T* y, BiGruCache<T>* c) {
  const int H = fwd.hidden;
  BUDVLN_CHECK_EQ(H, bwd.hidden);
  c->hf.resize(size_t(n) * H);
  c->hb.resize(size_t(n) * H);
  GruSequenceForward<T>(th, fwd, n, 1, x, nullptr, c->hf.data(), &c->cf, false);
  GruSequenceForward<T>(th, bwd, n, 1, x, nullptr, c->hb.data(), &c->cb, true);
  for (int t = 0; t < n; ++t) {
    std::copy_n(c->hf.data() + int64_t{t} * H, H, y + int64_t{t} * 2 * H);
    std::copy_n(c->hb.data() + int64_t{t} * H, H, y + int64_t{t} * 2 * H + H);
  }
}

template <typename T>
void BiGruBackward(const Threads* th, Workspace<T>* ws, const GruParams<T>& fwd,
                   const GruParams<T>& bwd, const GruGrads<T>& gf, const GruGrads<T>& gb, int n,
                   const T* x, const BiGruCache<T>& c, const T* dy, T* dx) {
  const int H = fwd.hidden;
  std::vector<T> dhf(size_t(n) * H), dhb(size_t(n) * H);
  for (int t = 0; t < n; ++t) {
    std::copy_n(dy + int64_t{t} * 2 * H, H, dhf.data() + int64_t{t} * H);
    std::copy_n(dy + int64_t{t} * 2 * H + H, H, dhb.data() + int64_t{t} * H);
  }
  std::vector<T> dxb;
  if (dx) dxb.resize(size_t(n) * fwd.in);
  GruSequenceBackward<T>(th, ws, fwd, gf, n, 1, x, nullptr, c.hf.data(), c.cf, dhf.data(), dx,
                         nullptr, false);
  GruSequenceBackward<T>(th, ws, bwd, gb, n, 1, x, nullptr, c.hb.data(), c.cb, dhb.data(),
                         dx ? dxb.data() : nullptr, nullptr, true);
  if (dx) {
    for (size_t j = 0; j < dxb.size(); ++j) dx[j] += dxb[j];
  }
}

// The argument is a type, which cannot be parenthesised.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define BUDVLN_INSTANTIATE_GRU(T)                                                                  \
  template void GruStepForward<T>(const Threads*, const GruParams<T>&, int, const T*, const T*,    \
                                  T*, T*, T*);                                                     \
  template void GruStepBackward<T>(const Threads*, const GruParams<T>&, int, const T*, const T*,   \
                                   const T*, T*, T*, T*);                                          \
  template void GruSequenceForward<T>(const Threads*, const GruParams<T>&, int, int, const T*,     \
                                      const T*, T*, GruCache<T>*, bool);                           \
  template void GruSequenceBackward<T>(const Threads*, Workspace<T>*, const GruParams<T>&,         \
                                       const GruGrads<T>&, int, int, const T*, const T*, const T*, \
                                       const GruCache<T>&, const T*, T*, T*, bool, int);           \
  template void BiGruForward<T>(const Threads*, const GruParams<T>&, const GruParams<T>&, int,     \
                                const T*, T*, BiGruCache<T>*);                                     \
  template void BiGruBackward<T>(const Threads*, Workspace<T>*, const GruParams<T>&,               \
                                 const GruParams<T>&, const GruGrads<T>&, const GruGrads<T>&, int, \
                                 const T*, const BiGruCache<T>&, const T*, T*);

// NOLINTEND(bugprone-macro-parentheses)

BUDVLN_INSTANTIATE_GRU(float)
BUDVLN_INSTANTIATE_GRU(double)

}  // namespace budvln::model
