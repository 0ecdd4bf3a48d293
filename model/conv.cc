#include "model/conv.h"

#include <algorithm>
#include <vector>

#include "model/gemm.h"
#include "model/layers.h"

namespace budvln::model {
namespace {

// Images per weight-gradient partial sum; partials are added in chunk order.
constexpr int kGradChunk = 32;

// Im2col without branches in the inner loop: each input row is first split
// into `stride` phases (phase p holds x[j * stride + p]) with zero margins, so
// the inputs of one output row for a given kernel column, x[ox * stride + d]
// for ox in [0, Wo), are one contiguous run of a phase: a plain copy.
struct PhaseLayout {
  int phases, margin, len;  // len = margin + ceil(in_w / stride) + margin
  explicit PhaseLayout(const ConvShape& s)
      : phases(s.stride),
        margin((s.pad + s.stride - 1) / s.stride + (s.kernel + s.stride - 1) / s.stride + 1),
        len(2 * margin + (s.in_w + s.stride - 1) / s.stride) {}
  int64_t row() const { return int64_t{phases} * len; }
  // Offset, inside one split row, of x[ox * stride + d] at ox = 0.
  int64_t Start(int stride, int d) const {
    const int phase = ((d % stride) + stride) % stride;
    const int base = (d - phase) / stride;
    return int64_t{phase} * len + margin + base;
  }
};

template <typename T>
T* Scratch(int slot, size_t n) {
  thread_local std::vector<T> buf[1];
  if (buf[slot].size() < n) buf[slot].resize(n);
  return buf[slot].data();
}

// col [Cin*k*k, Ho*Wo] from one image x [Cin, H, W].
template <typename T>
void Im2Col(const ConvShape& s, const T* x, T* col) {
  const int ho = s.out_h(), wo = s.out_w(), k = s.kernel, st = s.stride;
  const PhaseLayout pl(s);
  T* split = Scratch<T>(0, size_t(s.in_c) * s.in_h * pl.row());
  for (int64_t r = 0; r < int64_t{s.in_c} * s.in_h; ++r) {
    const T* in = x + r * s.in_w;
    T* out = split + r * pl.row();
    for (int p = 0; p < st; ++p) {
      T* o = out + int64_t{p} * pl.len;
      std::fill_n(o, pl.margin, T(0));
      int j = 0;
      for (int ix = p; ix < s.in_w; ++j, ix += st) o[pl.margin + j] = in[ix];
      std::fill(o + pl.margin + j, o + pl.len, T(0));
    }
  }
  for (int c = 0; c < s.in_c; ++c) {
    for (int ky = 0; ky < k; ++ky) {
      for (int kx = 0; kx < k; ++kx) {
        T* row = col + (int64_t{(c * k + ky) * k + kx}) * ho * wo;
        const int64_t start = pl.Start(st, kx - s.pad);
        for (int oy = 0; oy < ho; ++oy) {
          const int iy = oy * st - s.pad + ky;
          T* out = row + int64_t{oy} * wo;
          if (iy < 0 || iy >= s.in_h) {
            std::fill_n(out, wo, T(0));
          } else {
            std::copy_n(split + (int64_t{c} * s.in_h + iy) * pl.row() + start, wo, out);
          }
        }
      }
    }
  }
}

// Output columns ox whose input column ox * stride - pad + kx lies inside
// [0, in_w): [*lo, *hi).
inline void ValidRange(const ConvShape& s, int kx, int wo, int* lo, int* hi) {
  const int first = s.pad - kx;  // need ox * stride >= first
  *lo = first <= 0 ? 0 : (first + s.stride - 1) / s.stride;
  const int last = s.in_w - 1 + s.pad - kx;  // need ox * stride <= last
  *hi = last < 0 ? 0 : std::min(wo, last / s.stride + 1);
  if (*lo > *hi) *lo = *hi;
}

// dx [Cin, H, W] (overwritten) from dcol [Cin*k*k, Ho*Wo]: a strided
// scatter-add straight into dx (no zeroed split buffer to fill and read back).
template <typename T>
void Col2Im(const ConvShape& s, const T* col, T* dx) {
  const int ho = s.out_h(), wo = s.out_w(), k = s.kernel, st = s.stride;
  std::fill_n(dx, s.in_size(), T(0));
  for (int c = 0; c < s.in_c; ++c) {
    for (int ky = 0; ky < k; ++ky) {
      for (int kx = 0; kx < k; ++kx) {
        const T* row = col + (int64_t{(c * k + ky) * k + kx}) * ho * wo;
        int lo, hi;
        ValidRange(s, kx, wo, &lo, &hi);
        for (int oy = 0; oy < ho; ++oy) {
          const int iy = oy * st - s.pad + ky;
          if (iy < 0 || iy >= s.in_h) continue;
          T* out = dx + (int64_t{c} * s.in_h + iy) * s.in_w - s.pad + kx;
          const T* in = row + int64_t{oy} * wo;
          for (int ox = lo; ox < hi; ++ox) out[ox * st] += in[ox];
        }
      }
    }
  }
}

// Grow-only per-thread im2col buffer.
template <typename T>
T* ColScratch(size_t n) {
  thread_local std::vector<T> col;
  if (col.size() < n) col.resize(n);
  return col.data();
}

}  // namespace

template <typename T>
void Conv2dForward(const Threads& th, const ConvShape& s, int N, const T* w, const T* b, const T* x,
                   T* y, bool relu) {
  const int hw = s.out_h() * s.out_w();
  th.For(N, [&](int64_t i) {
    T* col = ColScratch<T>(size_t(s.col_rows()) * hw);
    Im2Col(s, x + i * s.in_size(), col);
    T* yi = y + i * s.out_size();
    // y[Cout, HoWo] = W[Cout, CKK] col[CKK, HoWo]
    GemmNN<T>(nullptr, s.out_c, hw, s.col_rows(), w, col, yi, false);
    for (int c = 0; c < s.out_c; ++c) {
      T* row = yi + int64_t{c} * hw;
      for (int j = 0; j < hw; ++j) row[j] += b[c];
    }
    if (relu) ReluForward<T>(s.out_size(), yi);
  });
}

template <typename T>
void Conv2dBackward(const Threads& th, const ConvShape& s, int N, const T* w, const T* x,
                    const T* y, T* dy, T* dx, T* dw, T* db, bool relu) {
  const int hw = s.out_h() * s.out_w();
  const int chunks = (N + kGradChunk - 1) / kGradChunk;
  const bool params = dw != nullptr || db != nullptr;
  // Per-chunk partial [dw | db], summed in chunk order below.
  const int64_t part = s.weight_size() + s.out_c;
  // Reused between calls (a fresh multi-MB buffer costs page faults).
  // (The tasks below run on other threads, whose thread_local is another
  // object: they use this thread's buffer through `partials`.)
  thread_local std::vector<T> partial;
  partial.assign(params ? size_t(chunks) * part : 0, T(0));
  T* const partials = partial.data();
  th.For(chunks, [&](int64_t chunk) {
    T* col = ColScratch<T>(size_t(s.col_rows()) * hw);
    T* pw = params ? partials + chunk * part : nullptr;
    const int end = std::min<int>(N, (chunk + 1) * kGradChunk);
    for (int i = chunk * kGradChunk; i < end; ++i) {
      T* dyi = dy + int64_t{i} * s.out_size();
      if (relu) ReluBackward<T>(s.out_size(), y + int64_t{i} * s.out_size(), dyi);
      if (params) {
        Im2Col(s, x + int64_t{i} * s.in_size(), col);
        // dW[Cout, CKK] += dy[Cout, HoWo] col[CKK, HoWo]^T
        Gemm<T>(nullptr, false, true, s.out_c, s.col_rows(), hw, dyi, hw, col, hw, pw, s.col_rows(),
                true);
        T* pb = pw + s.weight_size();
        for (int c = 0; c < s.out_c; ++c) {
          const T* row = dyi + int64_t{c} * hw;
          T acc = 0;
          for (int j = 0; j < hw; ++j) acc += row[j];
          pb[c] += acc;
        }
      }
      if (dx) {
        // dcol[CKK, HoWo] = W[Cout, CKK]^T dy[Cout, HoWo]
        GemmTN<T>(nullptr, s.col_rows(), hw, s.out_c, w, dyi, col, false);
        Col2Im(s, col, dx + int64_t{i} * s.in_size());
      }
    }
  });
  if (!params) return;
  for (int c = 0; c < chunks; ++c) {
    const T* pw = partials + int64_t{c} * part;
    if (dw) {
      for (int64_t j = 0; j < s.weight_size(); ++j) dw[j] += pw[j];
    }
    if (db) {
      for (int j = 0; j < s.out_c; ++j) db[j] += pw[s.weight_size() + j];
    }
  }
}

template void Conv2dForward<float>(const Threads&, const ConvShape&, int, const float*,
                                   const float*, const float*, float*, bool);
template void Conv2dForward<double>(const Threads&, const ConvShape&, int, const double*,
                                    const double*, const double*, double*, bool);
template void Conv2dBackward<float>(const Threads&, const ConvShape&, int, const float*,
                                    const float*, const float*, float*, float*, float*, float*,
                                    bool);
template void Conv2dBackward<double>(const Threads&, const ConvShape&, int, const double*,
                                     const double*, const double*, double*, double*, double*,
                                     double*, bool);

}  // namespace budvln::model
