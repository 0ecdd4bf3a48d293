#include "model/conv.h"

// See gemm.cc: GCC 12's false uninitialized warnings inside AVX-512 intrinsics.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wignored-attributes"

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "core/error.h"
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

// Every input row of x [Cin, H, W] split into its phases (PhaseLayout), in a
// per-thread buffer: [Cin * H, pl.row()].
template <typename T>
const T* SplitPhases(const ConvShape& s, const PhaseLayout& pl, const T* x) {
  const int st = s.stride;
  const int64_t rows = int64_t{s.in_c} * s.in_h;
  T* split = Scratch<T>(0, size_t(rows) * pl.row());
  // The margins by one fill of the whole buffer (a fill per margin, four per
  // row, cost more than the copy).
  std::fill_n(split, rows * pl.row(), T(0));
  for (int64_t r = 0; r < rows; ++r) {
    const T* in = x + r * s.in_w;
    T* out = split + r * pl.row();
    for (int p = 0; p < st; ++p) {
      T* o = out + int64_t{p} * pl.len + pl.margin;
      int j = 0;
      for (int ix = p; ix < s.in_w; ++j, ix += st) o[j] = in[ix];
    }
  }
  return split;
}

// col [Cin*k*k, Ho*Wo] from one image x [Cin, H, W].
template <typename T>
void Im2Col(const ConvShape& s, const T* x, T* col) {
  const int ho = s.out_h(), wo = s.out_w(), k = s.kernel, st = s.stride;
  const PhaseLayout pl(s);
  const T* split = SplitPhases(s, pl, x);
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

// ---- Direct convolution (forward) -------------------------------------------
//
// For layers whose output rows are whole SIMD packets, the forward pass reads
// the phase-split input in place instead of building im2col's columns (a copy
// 2.25x the input at 3x3 / stride 2, which Eigen's product then packs again):
// for a kernel tap (c, ky, kx), the inputs of output row oy are one
// contiguous run of a phase. A tile of CB output channels x NV packets of
// positions stays in registers while the taps are summed, in the fixed order
// (c, ky, kx), by fused multiply-adds; so an output's value depends on its
// inputs alone (not on the image count or on the thread count). Taps that
// fall on the zero padding rows are skipped, those in the padding columns
// read the split rows' zero margins.

template <typename T>
using Packet = typename Eigen::internal::packet_traits<T>::type;
template <typename T>
constexpr int kLanes = Eigen::internal::unpacket_traits<Packet<T>>::size;
constexpr int kMaxChannelTile = 6;  // CB x NV <= 12 accumulators (16 AVX2 registers)
constexpr int kMaxPacketTile = 2;

// What every tile of one image reads: the split input, and per tap the
// offset of its run inside a split row.
template <typename T>
struct DirectInput {
  const ConvShape& s;
  const T* split;           // SplitPhases of the image
  int64_t row;              // a split row's length (PhaseLayout::row)
  std::vector<int64_t> at;  // [ky * k + kx]: offset of tap (ky, kx)'s input for ox = 0
                            // from the start of split row (c, oy * stride - pad)
};

// Channels co0 .. co0 + CB of NV packets of outputs of one image: packet v
// starts at output (oy, ox0) + v * step, step being one packet along the row
// or, for rows of one packet, one output row (a tile of NV rows, all of whose
// kernel rows lie inside the image). w and b point at channel co0; y at
// channel co0 of the image's output.
enum class Step { kAlongRow, kDownRows };
template <typename T, int CB, int NV, Step step>
void DirectTile(const DirectInput<T>& in, const T* w, const T* b, int oy, int ox0, T* y,
                bool relu) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  const ConvShape& s = in.s;
  const int k = s.kernel, K = s.col_rows(), wo = s.out_w(), hw = s.out_h() * wo;
  // Kernel rows ky whose input row oy * stride - pad + ky exists.
  const int iy0 = oy * s.stride - s.pad;
  const int ky_lo = std::max(0, -iy0), ky_hi = std::min(k, s.in_h - iy0);
  const int64_t in_step = step == Step::kAlongRow ? L : s.stride * in.row;
  const int64_t out_step = step == Step::kAlongRow ? L : wo;
  P acc[CB][NV];
  for (int j = 0; j < CB; ++j) {
    for (int v = 0; v < NV; ++v) acc[j][v] = ei::pset1<P>(T(0));
  }
  for (int c = 0; c < s.in_c; ++c) {
    const T* plane = in.split + (int64_t{c} * s.in_h + iy0) * in.row + ox0;
    for (int ky = ky_lo; ky < ky_hi; ++ky) {
      const int tap0 = (c * k + ky) * k;
      for (int kx = 0; kx < k; ++kx) {
        const T* src = plane + in.at[ky * k + kx];
        P xv[NV];
        for (int v = 0; v < NV; ++v) xv[v] = ei::ploadu<P>(src + v * in_step);
        for (int j = 0; j < CB; ++j) {
          const P wv = ei::pset1<P>(w[j * K + tap0 + kx]);
          for (int v = 0; v < NV; ++v) acc[j][v] = ei::pmadd(xv[v], wv, acc[j][v]);
        }
      }
    }
  }
  const P zero = ei::pset1<P>(T(0));
  for (int j = 0; j < CB; ++j) {
    const P bias = ei::pset1<P>(b[j]);
    for (int v = 0; v < NV; ++v) {
      P out = ei::padd(acc[j][v], bias);
      if (relu) out = ei::pmax(out, zero);
      ei::pstoreu(y + int64_t{j} * hw + int64_t{oy} * wo + ox0 + v * out_step, out);
    }
  }
}

template <typename T, int NV, Step step>
void DirectTileChannels(int cb, const DirectInput<T>& in, const T* w, const T* b, int oy, int ox0,
                        T* y, bool relu) {
  switch (cb) {
    case 1:
      return DirectTile<T, 1, NV, step>(in, w, b, oy, ox0, y, relu);
    case 2:
      return DirectTile<T, 2, NV, step>(in, w, b, oy, ox0, y, relu);
    case 3:
      return DirectTile<T, 3, NV, step>(in, w, b, oy, ox0, y, relu);
    case 4:
      return DirectTile<T, 4, NV, step>(in, w, b, oy, ox0, y, relu);
    case 5:
      return DirectTile<T, 5, NV, step>(in, w, b, oy, ox0, y, relu);
    default:
      return DirectTile<T, 6, NV, step>(in, w, b, oy, ox0, y, relu);
  }
}

// DirectInput::at for a shape.
inline std::vector<int64_t> TapOffsets(const ConvShape& s, const PhaseLayout& pl) {
  std::vector<int64_t> at(size_t(s.kernel) * s.kernel);
  for (int ky = 0; ky < s.kernel; ++ky) {
    for (int kx = 0; kx < s.kernel; ++kx) {
      at[ky * s.kernel + kx] = int64_t{ky} * pl.row() + pl.Start(s.stride, kx - s.pad);
    }
  }
  return at;
}

// The split image and its tap offsets.
template <typename T>
DirectInput<T> SplitForDirect(const ConvShape& s, const T* x) {
  const PhaseLayout pl(s);
  return DirectInput<T>{s, SplitPhases(s, pl, x), pl.row(), TapOffsets(s, pl)};
}

// One image: x [Cin, H, W] -> y [Cout, Ho, Wo].
template <typename T>
void DirectConvImage(const ConvShape& s, const T* w, const T* b, const T* x, T* y, bool relu) {
  static_assert(kMaxChannelTile == 6 && kMaxPacketTile == 2, "DirectTileChannels' cases");
  const DirectInput<T> in = SplitForDirect(s, x);
  const int packets = s.out_w() / kLanes<T>, K = s.col_rows();
  for (int co = 0; co < s.out_c; co += kMaxChannelTile) {
    const int cb = std::min(kMaxChannelTile, s.out_c - co);
    const T* wc = w + int64_t{co} * K;
    T* yc = y + int64_t{co} * s.out_h() * s.out_w();
    for (int oy = 0; oy < s.out_h();) {
      if (packets == 1) {
        // Rows of one packet: tiles of two rows where both rows' kernel rows
        // are all inside the image.
        const auto inside = [&](int r) {
          return r < s.out_h() && r * s.stride - s.pad >= 0 &&
                 r * s.stride - s.pad + s.kernel <= s.in_h;
        };
        if (inside(oy) && inside(oy + 1)) {
          DirectTileChannels<T, 2, Step::kDownRows>(cb, in, wc, b + co, oy, 0, yc, relu);
          oy += 2;
        } else {
          DirectTileChannels<T, 1, Step::kAlongRow>(cb, in, wc, b + co, oy, 0, yc, relu);
          oy += 1;
        }
        continue;
      }
      int v = 0;
      for (; v + kMaxPacketTile <= packets; v += kMaxPacketTile) {
        DirectTileChannels<T, kMaxPacketTile, Step::kAlongRow>(cb, in, wc, b + co, oy,
                                                               v * kLanes<T>, yc, relu);
      }
      if (v < packets) {
        DirectTileChannels<T, 1, Step::kAlongRow>(cb, in, wc, b + co, oy, v * kLanes<T>, yc, relu);
      }
      ++oy;
    }
  }
}

// ---- Direct weight gradient (backward) ---------------------------------------
//
// dW[co, c, ky, kx] += sum over (oy, ox) of dy[co, oy, ox] x[c, iy, ix]: for
// the shapes of the direct forward, the inputs of a tap along an output row
// are again one run of the split image, so the sum runs over packets of
// positions without im2col. A tile of CB output channels x KB taps (kx ..
// kx + KB of one (c, ky)) keeps one packet accumulator per weight; each is
// reduced across its lanes at the end (Eigen's predux, a fixed order) and
// added to dw: per image, in row order, whatever the thread count.
//
// It pays only where im2col's product is thin: measured on the default CNN
// (BM_ConvLayerBackward, medians of 7 alternated runs, AVX2), the first layer
// (3 channels, 27 taps) gains 1.23x, the 144- and 288-tap layers lose
// 0.89x / 0.83x against Eigen's product with its wider reuse of dy.
constexpr int kDirectGradMaxTaps = 32;
constexpr int kGradChannelTile = 4;  // CB x KB <= 12 accumulators
constexpr int kGradTapTile = 3;

template <typename T, int CB, int KB>
void DirectGradTile(const DirectInput<T>& in, const T* dy, int c, int ky, int kx0, T* dw) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  const ConvShape& s = in.s;
  const int k = s.kernel, K = s.col_rows(), wo = s.out_w(), hw = s.out_h() * wo;
  const int packets = wo / L;
  P acc[CB][KB];
  for (int j = 0; j < CB; ++j) {
    for (int t = 0; t < KB; ++t) acc[j][t] = ei::pset1<P>(T(0));
  }
  // Output rows whose input row oy * stride - pad + ky exists.
  const int oy_lo = std::max(0, (s.pad - ky + s.stride - 1) / s.stride);
  const int oy_hi = std::min(s.out_h(), (s.in_h - 1 + s.pad - ky) / s.stride + 1);
  for (int oy = oy_lo; oy < oy_hi; ++oy) {
    const int iy0 = oy * s.stride - s.pad;
    const T* plane = in.split + (int64_t{c} * s.in_h + iy0) * in.row;
    const T* d = dy + int64_t{oy} * wo;
    for (int v = 0; v < packets; ++v) {
      P xv[KB];
      for (int t = 0; t < KB; ++t) xv[t] = ei::ploadu<P>(plane + in.at[ky * k + kx0 + t] + v * L);
      for (int j = 0; j < CB; ++j) {
        const P dv = ei::ploadu<P>(d + int64_t{j} * hw + v * L);
        for (int t = 0; t < KB; ++t) acc[j][t] = ei::pmadd(dv, xv[t], acc[j][t]);
      }
    }
  }
  for (int j = 0; j < CB; ++j) {
    for (int t = 0; t < KB; ++t)
      dw[int64_t{j} * K + (c * k + ky) * k + kx0 + t] += ei::predux(acc[j][t]);
  }
}

template <typename T, int KB>
void DirectGradTileChannels(int cb, const DirectInput<T>& in, const T* dy, int c, int ky, int kx0,
                            T* dw) {
  switch (cb) {
    case 1:
      return DirectGradTile<T, 1, KB>(in, dy, c, ky, kx0, dw);
    case 2:
      return DirectGradTile<T, 2, KB>(in, dy, c, ky, kx0, dw);
    case 3:
      return DirectGradTile<T, 3, KB>(in, dy, c, ky, kx0, dw);
    default:
      return DirectGradTile<T, 4, KB>(in, dy, c, ky, kx0, dw);
  }
}

// dw [Cout, Cin*k*k] += the weight gradient of one image (x [Cin, H, W],
// dy [Cout, Ho, Wo]).
template <typename T>
void DirectWeightGradImage(const ConvShape& s, const T* x, const T* dy, T* dw) {
  static_assert(kGradChannelTile == 4 && kGradTapTile == 3, "DirectGrad*Channels' cases");
  const DirectInput<T> in = SplitForDirect(s, x);
  const int hw = s.out_h() * s.out_w();
  for (int co = 0; co < s.out_c; co += kGradChannelTile) {
    const int cb = std::min(kGradChannelTile, s.out_c - co);
    const T* d = dy + int64_t{co} * hw;
    T* g = dw + int64_t{co} * s.col_rows();
    for (int c = 0; c < s.in_c; ++c) {
      for (int ky = 0; ky < s.kernel; ++ky) {
        for (int kx = 0; kx < s.kernel; kx += kGradTapTile) {
          switch (std::min(kGradTapTile, s.kernel - kx)) {
            case 1:
              DirectGradTileChannels<T, 1>(cb, in, d, c, ky, kx, g);
              break;
            case 2:
              DirectGradTileChannels<T, 2>(cb, in, d, c, ky, kx, g);
              break;
            default:
              DirectGradTileChannels<T, 3>(cb, in, d, c, ky, kx, g);
              break;
          }
        }
      }
    }
  }
}

// ---- Direct input gradient (backward) ----------------------------------------
//
// dx[c, iy, ix] = sum over taps and co of W[co, c, ky, kx] dy[co, oy, ox]:
// run in the phase-split layout, where the inputs a tap reaches along an
// output row are one run, and then put back in row order. A tile of CB input
// channels x NV packets of positions sums over the output channels co in
// registers and adds the result to its run of the split gradient (taps in
// the fixed order ky, kx; rows in order); the margins the taps reach are the
// padding, dropped when the split is put back.
template <typename T, int CB, int NV, Step step>
void DirectInputGradTile(const DirectInput<T>& g, const T* w, const T* dy, int c0, int ky, int kx,
                         int oy, int ox0, T* dsplit) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  const ConvShape& s = g.s;
  const int k = s.kernel, K = s.col_rows(), wo = s.out_w(), hw = s.out_h() * wo;
  const int64_t in_step = step == Step::kAlongRow ? L : s.stride * g.row;
  const int64_t out_step = step == Step::kAlongRow ? L : wo;
  P acc[CB][NV];
  for (int j = 0; j < CB; ++j) {
    for (int v = 0; v < NV; ++v) acc[j][v] = ei::pset1<P>(T(0));
  }
  const T* d = dy + int64_t{oy} * wo + ox0;
  const T* wt = w + int64_t{c0} * k * k + ky * k + kx;  // W[co, c0 + j, ky, kx] = wt[co*K + j*k*k]
  for (int co = 0; co < s.out_c; ++co) {
    P dv[NV];
    for (int v = 0; v < NV; ++v) dv[v] = ei::ploadu<P>(d + int64_t{co} * hw + v * out_step);
    for (int j = 0; j < CB; ++j) {
      const P wv = ei::pset1<P>(wt[int64_t{co} * K + j * k * k]);
      for (int v = 0; v < NV; ++v) acc[j][v] = ei::pmadd(dv[v], wv, acc[j][v]);
    }
  }
  const int iy0 = oy * s.stride - s.pad;
  for (int j = 0; j < CB; ++j) {
    T* run = dsplit + (int64_t{c0 + j} * s.in_h + iy0) * g.row + g.at[ky * k + kx] + ox0;
    for (int v = 0; v < NV; ++v) {
      T* at = run + v * in_step;
      ei::pstoreu(at, ei::padd(ei::ploadu<P>(at), acc[j][v]));
    }
  }
}

template <typename T, int NV, Step step>
void DirectInputGradChannels(int cb, const DirectInput<T>& g, const T* w, const T* dy, int c0,
                             int ky, int kx, int oy, int ox0, T* dsplit) {
  switch (cb) {
    case 1:
      return DirectInputGradTile<T, 1, NV, step>(g, w, dy, c0, ky, kx, oy, ox0, dsplit);
    case 2:
      return DirectInputGradTile<T, 2, NV, step>(g, w, dy, c0, ky, kx, oy, ox0, dsplit);
    case 3:
      return DirectInputGradTile<T, 3, NV, step>(g, w, dy, c0, ky, kx, oy, ox0, dsplit);
    case 4:
      return DirectInputGradTile<T, 4, NV, step>(g, w, dy, c0, ky, kx, oy, ox0, dsplit);
    case 5:
      return DirectInputGradTile<T, 5, NV, step>(g, w, dy, c0, ky, kx, oy, ox0, dsplit);
    default:
      return DirectInputGradTile<T, 6, NV, step>(g, w, dy, c0, ky, kx, oy, ox0, dsplit);
  }
}

// dx [Cin, H, W] (overwritten) of one image from dy [Cout, Ho, Wo].
template <typename T>
void DirectInputGradImage(const ConvShape& s, const T* w, const T* dy, T* dx) {
  const PhaseLayout pl(s);
  const int64_t rows = int64_t{s.in_c} * s.in_h;
  T* dsplit = Scratch<T>(0, size_t(rows) * pl.row());
  std::fill_n(dsplit, rows * pl.row(), T(0));
  const DirectInput<T> g{s, dsplit, pl.row(), TapOffsets(s, pl)};
  const int packets = s.out_w() / kLanes<T>;
  // Output rows oy whose input row for kernel row ky exists.
  const auto valid = [&](int oy, int ky) {
    const int iy = oy * s.stride - s.pad + ky;
    return oy < s.out_h() && iy >= 0 && iy < s.in_h;
  };
  for (int c = 0; c < s.in_c; c += kMaxChannelTile) {
    const int cb = std::min(kMaxChannelTile, s.in_c - c);
    for (int ky = 0; ky < s.kernel; ++ky) {
      for (int kx = 0; kx < s.kernel; ++kx) {
        for (int oy = 0; oy < s.out_h();) {
          if (!valid(oy, ky)) {
            ++oy;
            continue;
          }
          if (packets == 1) {
            if (valid(oy + 1, ky)) {
              DirectInputGradChannels<T, 2, Step::kDownRows>(cb, g, w, dy, c, ky, kx, oy, 0,
                                                             dsplit);
              oy += 2;
            } else {
              DirectInputGradChannels<T, 1, Step::kAlongRow>(cb, g, w, dy, c, ky, kx, oy, 0,
                                                             dsplit);
              oy += 1;
            }
            continue;
          }
          int v = 0;
          for (; v + kMaxPacketTile <= packets; v += kMaxPacketTile) {
            DirectInputGradChannels<T, kMaxPacketTile, Step::kAlongRow>(cb, g, w, dy, c, ky, kx, oy,
                                                                        v * kLanes<T>, dsplit);
          }
          if (v < packets) {
            DirectInputGradChannels<T, 1, Step::kAlongRow>(cb, g, w, dy, c, ky, kx, oy,
                                                           v * kLanes<T>, dsplit);
          }
          ++oy;
        }
      }
    }
  }
  // Back to row order: dx[c, iy, ix] = split[(c, iy), phase ix % stride, ix / stride].
  for (int64_t r = 0; r < rows; ++r) {
    const T* in = dsplit + r * pl.row();
    T* out = dx + r * s.in_w;
    for (int p = 0; p < s.stride; ++p) {
      const T* o = in + int64_t{p} * pl.len + pl.margin;
      int j = 0;
      for (int ix = p; ix < s.in_w; ++j, ix += s.stride) out[ix] = o[j];
    }
  }
}

// ---- Direct convolution across channels (forward, narrow rows) ---------------
//
// For layers whose rows are narrower than a packet (the default CNN's 4x4
// last layer) but whose output channels are whole packets: packets run
// along the output channels instead, over the weights transposed once per
// call to wt [Cin*k*k, Cout]; a tile of PB positions x CV channel packets
// sums the taps in the order (c, ky, kx), an input broadcast per position
// and tap (zero on a padding row). Results go back to channel-major order
// through a small per-tile transpose.
constexpr int kChannelPacketTile = 4;  // CV <= 4 packets; PB x CV <= 12

template <typename T, int PB, int CV>
void ChannelTile(const DirectInput<T>& in, const T* wt, const T* b, int p0, int c0, T* y,
                 bool relu) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  const ConvShape& s = in.s;
  const int k = s.kernel, wo = s.out_w(), hw = s.out_h() * wo, Cout = s.out_c;
  int iy0[PB];
  const T* base[PB];
  for (int p = 0; p < PB; ++p) {
    const int oy = (p0 + p) / wo, ox = (p0 + p) % wo;
    iy0[p] = oy * s.stride - s.pad;
    base[p] = in.split + int64_t{iy0[p]} * in.row + ox;  // + c * H * row + at[tap]
  }
  P acc[PB][CV];
  for (int p = 0; p < PB; ++p) {
    for (int v = 0; v < CV; ++v) acc[p][v] = ei::pset1<P>(T(0));
  }
  for (int c = 0; c < s.in_c; ++c) {
    const int64_t plane = int64_t{c} * s.in_h * in.row;
    for (int ky = 0; ky < k; ++ky) {
      bool valid[PB];
      for (int p = 0; p < PB; ++p) {
        valid[p] = static_cast<unsigned>(iy0[p] + ky) < static_cast<unsigned>(s.in_h);
      }
      for (int kx = 0; kx < k; ++kx) {
        const T* wk = wt + int64_t{(c * k + ky) * k + kx} * Cout + c0;
        const int64_t at = plane + in.at[ky * k + kx];
        // PB broadcasts, then one weight packet at a time: PB x CV + PB + 1
        // registers (16 at 3 x 4 on AVX2).
        P xb[PB];
        for (int p = 0; p < PB; ++p) xb[p] = ei::pset1<P>(valid[p] ? base[p][at] : T(0));
        for (int v = 0; v < CV; ++v) {
          const P wv = ei::ploadu<P>(wk + v * L);
          for (int p = 0; p < PB; ++p) acc[p][v] = ei::pmadd(wv, xb[p], acc[p][v]);
        }
      }
    }
  }
  const P zero = ei::pset1<P>(T(0));
  alignas(64) T lanes[L];
  for (int v = 0; v < CV; ++v) {
    const P bias = ei::ploadu<P>(b + c0 + v * L);
    for (int p = 0; p < PB; ++p) {
      P out = ei::padd(acc[p][v], bias);
      if (relu) out = ei::pmax(out, zero);
      ei::pstoreu(lanes, out);
      for (int l = 0; l < L; ++l) y[int64_t{c0 + v * L + l} * hw + p0 + p] = lanes[l];
    }
  }
}

// pb positions: 1 to 4, and at most 12 / CV (the caller's tiles).
template <typename T, int CV>
void ChannelTilePositions(int pb, const DirectInput<T>& in, const T* wt, const T* b, int p0, int c0,
                          T* y, bool relu) {
  switch (pb) {
    case 1:
      return ChannelTile<T, 1, CV>(in, wt, b, p0, c0, y, relu);
    case 2:
      return ChannelTile<T, 2, CV>(in, wt, b, p0, c0, y, relu);
    case 3:
      return ChannelTile<T, 3, CV>(in, wt, b, p0, c0, y, relu);
    default:
      if constexpr (4 * CV <= 12) {
        return ChannelTile<T, 4, CV>(in, wt, b, p0, c0, y, relu);
      } else {
        BUDVLN_CHECK(false) << pb << " positions x " << CV << " packets";
      }
  }
}

template <typename T>
bool ChannelDirectApplies(const ConvShape& s) {
  return s.out_c % kLanes<T> == 0;
}

// One image: x [Cin, H, W] -> y [Cout, Ho, Wo], wt = W transposed [CKK, Cout].
template <typename T>
void ChannelDirectImage(const ConvShape& s, const T* wt, const T* b, const T* x, T* y, bool relu) {
  const DirectInput<T> in = SplitForDirect(s, x);
  const int positions = s.out_h() * s.out_w(), packets = s.out_c / kLanes<T>;
  for (int cv = 0; cv < packets; cv += kChannelPacketTile) {
    const int nv = std::min(kChannelPacketTile, packets - cv), c0 = cv * kLanes<T>;
    const int pb = std::min(4, 12 / nv);  // positions per tile
    for (int p0 = 0; p0 < positions; p0 += pb) {
      const int n = std::min(pb, positions - p0);
      switch (nv) {
        case 1:
          ChannelTilePositions<T, 1>(n, in, wt, b, p0, c0, y, relu);
          break;
        case 2:
          ChannelTilePositions<T, 2>(n, in, wt, b, p0, c0, y, relu);
          break;
        case 3:
          ChannelTilePositions<T, 3>(n, in, wt, b, p0, c0, y, relu);
          break;
        default:
          ChannelTilePositions<T, 4>(n, in, wt, b, p0, c0, y, relu);
          break;
      }
    }
  }
}

}  // namespace

template <typename T>
bool ConvForwardIsDirect(const ConvShape& s) {
  return s.out_w() % kLanes<T> == 0;
}

template <typename T>
void Conv2dForward(const Threads& th, const ConvShape& s, int N, const T* w, const T* b, const T* x,
                   T* y, bool relu) {
  if (!ConvForwardIsDirect<T>(s)) {
    if (!ChannelDirectApplies<T>(s)) return Conv2dForwardIm2Col(th, s, N, w, b, x, y, relu);
    const int K = s.col_rows();
    std::vector<T> wt(size_t(K) * s.out_c);
    for (int co = 0; co < s.out_c; ++co) {
      for (int kk = 0; kk < K; ++kk) wt[size_t(kk) * s.out_c + co] = w[int64_t{co} * K + kk];
    }
    th.For(N, [&](int64_t i) {
      ChannelDirectImage(s, wt.data(), b, x + i * s.in_size(), y + i * s.out_size(), relu);
    });
    return;
  }
  th.For(N, [&](int64_t i) {
    DirectConvImage(s, w, b, x + i * s.in_size(), y + i * s.out_size(), relu);
  });
}

template <typename T>
void Conv2dForwardIm2Col(const Threads& th, const ConvShape& s, int N, const T* w, const T* b,
                         const T* x, T* y, bool relu) {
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
  const bool direct = ConvForwardIsDirect<T>(s) && s.col_rows() <= kDirectGradMaxTaps;
  const bool direct_dx = ConvForwardIsDirect<T>(s);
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
        if (direct) {
          DirectWeightGradImage(s, x + int64_t{i} * s.in_size(), dyi, pw);
        } else {
          Im2Col(s, x + int64_t{i} * s.in_size(), col);
          // dW[Cout, CKK] += dy[Cout, HoWo] col[CKK, HoWo]^T
          Gemm<T>(nullptr, false, true, s.out_c, s.col_rows(), hw, dyi, hw, col, hw, pw,
                  s.col_rows(), true);
        }
        T* pb = pw + s.weight_size();
        for (int c = 0; c < s.out_c; ++c) {
          const T* row = dyi + int64_t{c} * hw;
          T acc = 0;
          for (int j = 0; j < hw; ++j) acc += row[j];
          pb[c] += acc;
        }
      }
      if (dx) {
        if (direct_dx) {
          DirectInputGradImage(s, w, dyi, dx + int64_t{i} * s.in_size());
        } else {
          // dcol[CKK, HoWo] = W[Cout, CKK]^T dy[Cout, HoWo]
          GemmTN<T>(nullptr, s.col_rows(), hw, s.out_c, w, dyi, col, false);
          Col2Im(s, col, dx + int64_t{i} * s.in_size());
        }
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
template bool ConvForwardIsDirect<float>(const ConvShape&);
template bool ConvForwardIsDirect<double>(const ConvShape&);
template void Conv2dForwardIm2Col<float>(const Threads&, const ConvShape&, int, const float*,
                                         const float*, const float*, float*, bool);
template void Conv2dForwardIm2Col<double>(const Threads&, const ConvShape&, int, const double*,
                                          const double*, const double*, double*, bool);
template void Conv2dBackward<float>(const Threads&, const ConvShape&, int, const float*,
                                    const float*, const float*, float*, float*, float*, float*,
                                    bool);
template void Conv2dBackward<double>(const Threads&, const ConvShape&, int, const double*,
                                     const double*, const double*, double*, double*, double*,
                                     double*, bool);

}  // namespace budvln::model
