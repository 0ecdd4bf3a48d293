#include "model/conv.h"

// See gemm.cc: GCC 12's false uninitialized warnings inside AVX-512 intrinsics.
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wignored-attributes"

#include <Eigen/Core>
#include <algorithm>
#include <optional>
#include <utility>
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

// One thread's buffers of the caller's Workspace (workspace.h), which every
// per-image function below takes from the loop piece that runs it.
template <typename T>
using Buffers = typename Workspace<T>::Buffers;

// Buffers laid out with zero padding (the phase split's margins and zero
// row, the padded planes' borders) are zeroed only when the shape differs
// from the one they were last zeroed for: every image of one shape writes
// the same data runs in full and never the padding, so a thread's next image
// of that shape (the rest of the batch) finds the zeros in place (a fill of
// the whole buffer per image wrote more than the split's copy of the data).
inline typename Buffers<float>::Key ZeroKey(const ConvShape& s) {
  return {s.in_c, s.in_h, s.in_w, s.out_c, s.kernel, s.stride, s.pad, 0};
}

// Runs f(std::integral_constant<int, W>{}) for the W among Widths equal to
// n, or f(std::integral_constant<int, 0>{}) when none is: a row kernel
// specialised for the default CNN's widths, with a run-time width (0) for
// the others.
template <int... Widths, typename F>
void WithWidth(int n, F&& f) {
  if (!((n == Widths && (f(std::integral_constant<int, Widths>{}), true)) || ...)) {
    f(std::integral_constant<int, 0>{});
  }
}

// Stride 2, rows of W inputs (W > 0: a compile-time width, so the loop of a
// narrow layer's row, 4 pairs at 8 inputs, is unrolled instead of running
// as a scalar remainder; W = 0: the shape's width): both phases in one loop
// that the compiler vectorises (a strided loop per phase stays scalar).
template <typename T, int W>
void SplitRowsStride2(const ConvShape& s, const PhaseLayout& pl, const T* x, int64_t rows,
                      T* split) {
  const int in_w = W > 0 ? W : s.in_w, pairs = in_w / 2;
  for (int64_t r = 0; r < rows; ++r) {
    const T* __restrict in = x + r * in_w;
    T* __restrict even = split + r * pl.row() + pl.margin;
    T* __restrict odd = even + pl.len;
    for (int j = 0; j < pairs; ++j) {
      even[j] = in[2 * j];
      odd[j] = in[2 * j + 1];
    }
    if (in_w % 2) even[pairs] = in[in_w - 1];
  }
}

// Every input row of x [Cin, H, W] split into its phases (PhaseLayout), in a
// per-thread buffer: [Cin * H, pl.row()], then one row of zeros (what a tap
// on a padding row reads).
template <typename T>
const T* SplitPhases(Buffers<T>& buf, const ConvShape& s, const PhaseLayout& pl, const T* x) {
  const int st = s.stride;
  const int64_t rows = int64_t{s.in_c} * s.in_h;
  T* split = buf.Zeroed(Role::kConvSplit, size_t(rows + 1) * pl.row(), ZeroKey(s));
  if (st == 2) {
    WithWidth<8, 16, 32, 64>(s.in_w,
                             [&](auto W) { SplitRowsStride2<T, W.value>(s, pl, x, rows, split); });
    return split;
  }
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

// col [Cin*k*k, Ho*Wo] from one image x [Cin, H, W]. Each output row's
// inputs are one copy of Wo values: of a compile-time length for the default
// CNN's row widths (W > 0: a few vector moves where std::copy_n called
// memmove per row, a tenth of the 8-wide layer's im2col forward pass), of
// the shape's otherwise (W = 0).
template <typename T, int W>
void Im2ColRows(Buffers<T>& buf, const ConvShape& s, const T* x, T* col) {
  const int ho = s.out_h(), wo = W > 0 ? W : s.out_w(), k = s.kernel, st = s.stride;
  const PhaseLayout pl(s);
  const T* split = SplitPhases(buf, s, pl, x);
  for (int c = 0; c < s.in_c; ++c) {
    for (int ky = 0; ky < k; ++ky) {
      for (int kx = 0; kx < k; ++kx) {
        T* row = col + (int64_t{(c * k + ky) * k + kx}) * ho * wo;
        const int64_t start = pl.Start(st, kx - s.pad);
        for (int oy = 0; oy < ho; ++oy) {
          const int iy = oy * st - s.pad + ky;
          T* __restrict out = row + int64_t{oy} * wo;
          if (iy < 0 || iy >= s.in_h) {
            for (int j = 0; j < wo; ++j) out[j] = T(0);
          } else {
            const T* __restrict in = split + (int64_t{c} * s.in_h + iy) * pl.row() + start;
            for (int j = 0; j < wo; ++j) out[j] = in[j];
          }
        }
      }
    }
  }
}

template <typename T>
void Im2Col(Buffers<T>& buf, const ConvShape& s, const T* x, T* col) {
  WithWidth<4, 8, 16, 32>(s.out_w(), [&](auto W) { Im2ColRows<T, W.value>(buf, s, x, col); });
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
// fall on the zero padding rows read the split's zero row, those in the
// padding columns the split rows' zero margins.

template <typename T>
using Packet = typename Eigen::internal::packet_traits<T>::type;
template <typename T>
constexpr int kLanes = Eigen::internal::unpacket_traits<Packet<T>>::size;
// Left alone, GCC folds a packet used by several multiply-adds of a tile
// into each of them as a memory operand (a load per FMA), and the kernel is
// bound by loads; an empty asm that claims to change the packet makes it
// keep the packet in a register. Where a tile needs all 16 AVX2 registers
// (12 accumulators, 3 operands, the one streamed) the hint made GCC 12 spill
// to the stack instead, so it is used only where measured faster (the
// direct input gradient's dy packets).
template <typename P>
inline void KeepInRegister(P& p) {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  asm("" : "+x"(p));
#else
  (void)p;
#endif
}

// Runs f(std::integral_constant<int, n>{}) for a run-time n in [1, Max]:
// the tile kernels take their register-tile extents as template arguments
// (each extent its own instantiation, accumulators in registers), and a
// ragged edge picks the smaller one.
template <int Max, typename F>
void WithExtent(int n, F&& f) {
  BUDVLN_CHECK(n >= 1 && n <= Max) << "tile extent " << n << " of at most " << Max;
  [&]<int... I>(std::integer_sequence<int, I...>) {
    (void)((n == I + 1 && (f(std::integral_constant<int, I + 1>{}), true)) || ...);
  }
  (std::make_integer_sequence<int, Max>{});
}

// f(first, extent) over blocks covering [0, n) in order, as few as blocks
// of at most `most` allow and of near-equal extents (16 at 3 per block: 3,
// 3, 3, 3, 2, 2, not a last block of one).
template <typename F>
void ForEvenBlocks(int n, int most, F&& f) {
  const int blocks = (n + most - 1) / most;
  for (int b = 0, first = 0; b < blocks; ++b) {
    const int extent = n / blocks + (b < n % blocks ? 1 : 0);
    f(first, extent);
    first += extent;
  }
}

constexpr int kMaxChannelTile = 6;  // CB x NV <= 12 accumulators (16 AVX2 registers)
constexpr int kMaxPacketTile = 2;

// What every tile of one image reads: the split input, and per tap the
// offset of its run inside a split row.
template <typename T>
struct DirectInput {
  const ConvShape& s;
  const T* split;               // SplitPhases of the image
  int64_t row;                  // a split row's length (PhaseLayout::row)
  std::vector<int64_t> at;      // [ky * k + kx]: offset of tap (ky, kx)'s input for ox = 0
                                // from the start of split row (c, oy * stride - pad)
  const T* zero_row = nullptr;  // a split row of zeros (SplitPhases' last)
};

// Channels co0 .. co0 + CB of NV packets of outputs of one image: packet v
// starts at output (oy, ox0) + v * step, step being one packet along the row
// or, for rows of one packet, one output row (a tile of NV rows). Every tap
// is summed, in (c, ky, kx) order. `rows` is the image's row table for
// output row oy (RowTable): rows[v * R + c * k + ky] is the split row that
// kernel row (c, ky) of packet v's output row reads, the zero row when it
// lies in the padding (its products add exact zeros), so padding rows need
// no tile of their own; along a row every packet reads rows[c * k + ky].
// One loop over the R = Cin * k kernel rows, the k taps of a row unrolled
// when k is a compile-time KX (the default 3: per tap CB x NV multiply-adds,
// NV input loads and CB weight broadcasts, nothing else), the run-time
// kernel size otherwise (KX = 0). KK > 0 is the weight row's length K =
// Cin * k * k at compile time (the default CNN's three row-vectorised
// layers): every broadcast is then one base pointer and a constant offset
// and the loop over the kernel rows has a constant count (with a run-time
// K, GCC kept an index register per channel and spilled the tap offsets).
// w and b point at channel co0; y at channel co0 of the image's output.
enum class Step { kAlongRow, kDownRows };
template <typename T, int CB, int NV, Step step, int KX, int KK>
void DirectTile(const DirectInput<T>& in, const T* const* rows, const T* w, const T* b, int oy,
                int ox0, T* y, bool relu) {
  static_assert(KK == 0 || (KX > 0 && KK % (KX * KX) == 0), "a compile-time K needs k");
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  constexpr bool kDown = step == Step::kDownRows;
  const ConvShape& s = in.s;
  const int k = KX > 0 ? KX : s.kernel, K = KK > 0 ? KK : s.col_rows();
  const int wo = s.out_w(), hw = s.out_h() * wo;
  const int R = KK > 0 ? KK / KX : s.in_c * k;
  const int64_t out_step = kDown ? wo : L;
  // Tap (0, kx)'s offset within a split row, + ox0 (+ the packet's place
  // along the row).
  int64_t at[KX > 0 ? KX : 1][NV];
  const auto offset = [&](int kx, int v) { return in.at[kx] + ox0 + (kDown ? 0 : v * L); };
  if constexpr (KX > 0) {
    for (int kx = 0; kx < KX; ++kx) {
      for (int v = 0; v < NV; ++v) at[kx][v] = offset(kx, v);
    }
  }
  P acc[CB][NV];
  for (int j = 0; j < CB; ++j) {
    for (int v = 0; v < NV; ++v) acc[j][v] = ei::pset1<P>(T(0));
  }
  for (int r = 0; r < R; ++r) {
    const T* wr = w + int64_t{r} * k;  // channel j's weight of tap (r, kx): wr[j * K + kx]
    for (int kx = 0; kx < k; ++kx) {
      P xv[NV];
      for (int v = 0; v < NV; ++v) {
        const T* row = rows[kDown ? v * R + r : r];
        xv[v] = ei::ploadu<P>(row + (KX > 0 ? at[kx][v] : offset(kx, v)));
      }
      for (int j = 0; j < CB; ++j) {
        const P wv = ei::pset1<P>(wr[int64_t{j} * K + kx]);
        for (int v = 0; v < NV; ++v) acc[j][v] = ei::pmadd(xv[v], wv, acc[j][v]);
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

// cb channels, 1 <= cb <= kMaxChannelTile; 3 taps per kernel row unrolled, and in
// single precision the default CNN's weight-row lengths at compile time.
template <typename T, int NV, Step step>
void DirectTileChannels(int cb, const DirectInput<T>& in, const T* const* rows, const T* w,
                        const T* b, int oy, int ox0, T* y, bool relu) {
  WithExtent<kMaxChannelTile>(cb, [&](auto CB) {
    const auto tile = [&](auto KX, auto KK) {
      DirectTile<T, CB.value, NV, step, KX.value, KK.value>(in, rows, w, b, oy, ox0, y, relu);
    };
    using Zero = std::integral_constant<int, 0>;
    using Three = std::integral_constant<int, 3>;
    if (in.s.kernel != 3) return tile(Zero{}, Zero{});
    if constexpr (std::is_same_v<T, float>) {
      WithWidth<27, 144, 288>(in.s.col_rows(), [&](auto KK) { tile(Three{}, KK); });
    } else {
      tile(Three{}, Zero{});
    }
  });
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
DirectInput<T> SplitForDirect(Buffers<T>& buf, const ConvShape& s, const T* x) {
  const PhaseLayout pl(s);
  const T* split = SplitPhases(buf, s, pl, x);
  return DirectInput<T>{s, split, pl.row(), TapOffsets(s, pl),
                        split + int64_t{s.in_c} * s.in_h * pl.row()};
}

// The split rows that output rows oy .. oy + n read, n <= kMaxPacketTile:
// table[v * R + c * k + ky] for output row oy + v (R = Cin * k), the zero
// row for a kernel row in the padding (the tap offsets, DirectInput::at,
// count from kernel row 0).
template <typename T>
void RowTable(const DirectInput<T>& in, int oy, int n, const T** table) {
  const ConvShape& s = in.s;
  const int R = s.in_c * s.kernel;
  for (int v = 0; v < n; ++v) {
    for (int c = 0; c < s.in_c; ++c) {
      for (int ky = 0; ky < s.kernel; ++ky) {
        const int iy = (oy + v) * s.stride - s.pad + ky;
        table[v * R + c * s.kernel + ky] =
            iy >= 0 && iy < s.in_h ? in.split + (int64_t{c} * s.in_h + iy) * in.row : in.zero_row;
      }
    }
  }
}

// One image: x [Cin, H, W] -> y [Cout, Ho, Wo]. Output rows outer (a row
// table per row, or per two rows of one packet), channel tiles inner, of
// near-equal extents (32 channels: 6, 6, 5, 5, 5, 5, not five of 6 and a
// tile of 2 with a third of the accumulators). Rows of one packet (the
// 8-wide layer) take tiles of two rows, so every tile has the same 2
// packets x 6 channels: tiles of 3 rows x 4 channels (12 accumulators, 3
// inputs and a weight: all 16 registers) had GCC fold every input into
// each of its 4 multiply-adds as a memory operand (16 loads per 12):
// slower than the kernel before the row tables (0.67-0.95x, paired by
// bench/ab/conv_ab.sh; docs/history/benchmarks.md).
template <typename T>
void DirectConvImage(Buffers<T>& buf, const ConvShape& s, const T* w, const T* b, const T* x, T* y,
                     bool relu) {
  const DirectInput<T> in = SplitForDirect(buf, s, x);
  const int packets = s.out_w() / kLanes<T>, K = s.col_rows(), hw = s.out_h() * s.out_w();
  const bool down = packets == 1;
  std::vector<const T*>& table = buf.Pointers(Role::kConvRowTable);
  table.resize(size_t(kMaxPacketTile) * s.in_c * s.kernel);
  for (int oy = 0; oy < s.out_h();) {
    const int n = down ? std::min(kMaxPacketTile, s.out_h() - oy) : 1;
    RowTable(in, oy, n, table.data());
    ForEvenBlocks(s.out_c, kMaxChannelTile, [&](int co, int cb) {
      const T* wc = w + int64_t{co} * K;
      T* yc = y + int64_t{co} * hw;
      if (n == kMaxPacketTile) {  // two rows of one packet
        DirectTileChannels<T, kMaxPacketTile, Step::kDownRows>(cb, in, table.data(), wc, b + co, oy,
                                                               0, yc, relu);
        return;
      }
      int v = 0;  // (a last row of one packet: the loop below, once)
      for (; v + kMaxPacketTile <= packets; v += kMaxPacketTile) {
        DirectTileChannels<T, kMaxPacketTile, Step::kAlongRow>(cb, in, table.data(), wc, b + co, oy,
                                                               v * kLanes<T>, yc, relu);
      }
      if (v < packets) {
        DirectTileChannels<T, 1, Step::kAlongRow>(cb, in, table.data(), wc, b + co, oy,
                                                  v * kLanes<T>, yc, relu);
      }
    });
    oy += n;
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
    for (int v = 0; v < NV; ++v) {
      dv[v] = ei::ploadu<P>(d + int64_t{co} * hw + v * out_step);
      KeepInRegister(dv[v]);
    }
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
  WithExtent<kMaxChannelTile>(cb, [&](auto CB) {
    DirectInputGradTile<T, decltype(CB)::value, NV, step>(g, w, dy, c0, ky, kx, oy, ox0, dsplit);
  });
}

// dx [Cin, H, W] (overwritten) of one image from dy [Cout, Ho, Wo].
template <typename T>
void DirectInputGradImage(Buffers<T>& buf, const ConvShape& s, const T* w, const T* dy, T* dx) {
  const PhaseLayout pl(s);
  const int64_t rows = int64_t{s.in_c} * s.in_h;
  T* dsplit = buf.Get(Role::kConvSplitGrad, size_t(rows) * pl.row());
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
    if (s.stride == 2) {  // one loop of both phases, vectorised (as in SplitPhases)
      const T* even = in + pl.margin;
      const T* odd = in + pl.len + pl.margin;
      const int pairs = s.in_w / 2;
      for (int j = 0; j < pairs; ++j) {
        out[2 * j] = even[j];
        out[2 * j + 1] = odd[j];
      }
      if (s.in_w % 2) out[s.in_w - 1] = even[pairs];
      continue;
    }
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
// sums the taps in the order (c, ky, kx) in one loop over all of them, an
// input broadcast per position and tap from the zero-padded image (zero on
// padding). Results go back to channel-major order through a small
// per-tile transpose.
constexpr int kChannelPacketTile = 4;     // CV <= 4 packets of channels
constexpr int kChannelPositionTile = 4;   // PB <= 4 positions
constexpr int kChannelAccumulators = 12;  // PB x CV

// The image with `pad` zeros around every plane, [Cin, H + 2 pad, W + 2 pad],
// in a per-thread buffer: the input of tap (c, ky, kx) at output (oy, ox) is
// then at PaddedTaps::at[(c * k + ky) * k + kx] + (oy * Wp + ox) * stride,
// padding included, so a tile's inner loop runs over all taps at once.
struct PaddedTaps {
  int hp, wp;               // padded plane extents
  std::vector<int64_t> at;  // [Cin * k * k]
  explicit PaddedTaps(const ConvShape& s)
      : hp(s.in_h + 2 * s.pad), wp(s.in_w + 2 * s.pad), at(size_t(s.col_rows())) {
    const int k = s.kernel;
    for (int c = 0; c < s.in_c; ++c) {
      for (int ky = 0; ky < k; ++ky) {
        for (int kx = 0; kx < k; ++kx) {
          at[(c * k + ky) * k + kx] = (int64_t{c} * hp + ky) * wp + kx;
        }
      }
    }
  }
};

template <typename T>
const T* PadPlanes(Buffers<T>& buf, const ConvShape& s, const PaddedTaps& pt, const T* x) {
  const int64_t plane = int64_t{pt.hp} * pt.wp;
  T* padded = buf.Zeroed(Role::kConvPlanes, size_t(s.in_c) * plane, ZeroKey(s));
  for (int c = 0; c < s.in_c; ++c) {
    for (int iy = 0; iy < s.in_h; ++iy) {
      // A loop, not std::copy_n: a call to memmove per 8-wide row cost more.
      const T* __restrict in = x + (int64_t{c} * s.in_h + iy) * s.in_w;
      T* __restrict out = padded + c * plane + int64_t{iy + s.pad} * pt.wp + s.pad;
      for (int j = 0; j < s.in_w; ++j) out[j] = in[j];
    }
  }
  return padded;
}

template <typename T, int PB, int CV>
void ChannelTile(const ConvShape& s, const PaddedTaps& pt, const T* padded, const T* wt, const T* b,
                 int p0, int c0, T* y, bool relu) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  const int K = s.col_rows(), wo = s.out_w(), hw = s.out_h() * wo, Cout = s.out_c;
  const T* x[PB];  // position p's input for tap 0 (padded coordinates)
  for (int p = 0; p < PB; ++p) {
    const int oy = (p0 + p) / wo, ox = (p0 + p) % wo;
    x[p] = padded + (int64_t{oy} * pt.wp + ox) * s.stride;
  }
  P acc[PB][CV];
  for (int p = 0; p < PB; ++p) {
    for (int v = 0; v < CV; ++v) acc[p][v] = ei::pset1<P>(T(0));
  }
  const T* wk = wt + c0;
  for (int t = 0; t < K; ++t, wk += Cout) {
    const int64_t at = pt.at[t];
    // PB broadcasts, then one weight packet at a time: PB x CV + PB + 1
    // registers (16 at 3 x 4 on AVX2). No KeepInRegister on the weight
    // packet: with it GCC 12 spilled an accumulator to the stack, and the
    // tile ran at 0.78x the speed.
    P xb[PB];
    for (int p = 0; p < PB; ++p) xb[p] = ei::pset1<P>(x[p][at]);
    for (int v = 0; v < CV; ++v) {
      const P wv = ei::ploadu<P>(wk + v * L);
      for (int p = 0; p < PB; ++p) acc[p][v] = ei::pmadd(wv, xb[p], acc[p][v]);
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

// The channel kernels' tiles over `positions` positions x `packets` packets
// of channels, channel packets outer: f(PB, CV, p0, c0) with the tile's
// extents as std::integral_constant (PB x CV <= kChannelAccumulators), its
// first position and first channel.
template <typename T, int Accumulators = kChannelAccumulators, typename F>
void ForChannelTiles(int positions, int packets, F&& f) {
  for (int cv = 0; cv < packets; cv += kChannelPacketTile) {
    const int nv = std::min(kChannelPacketTile, packets - cv), c0 = cv * kLanes<T>;
    const int most = std::min(kChannelPositionTile, Accumulators / nv);
    ForEvenBlocks(positions, most, [&](int p0, int pb) {
      WithExtent<kChannelPacketTile>(nv, [&](auto CV) {
        WithExtent<kChannelPositionTile>(pb, [&](auto PB) {
          if constexpr (PB.value * CV.value <= Accumulators) {
            f(PB, CV, p0, c0);
          } else {
            BUDVLN_CHECK(false) << PB.value << " positions x " << CV.value << " packets";
          }
        });
      });
    });
  }
}

template <typename T>
bool ChannelDirectApplies(const ConvShape& s) {
  return s.out_c % kLanes<T> == 0;
}

// One image: x [Cin, H, W] -> y [Cout, Ho, Wo], wt = W transposed [CKK, Cout].
template <typename T>
void ChannelDirectImage(Buffers<T>& buf, const ConvShape& s, const PaddedTaps& pt, const T* wt,
                        const T* b, const T* x, T* y, bool relu) {
  const T* padded = PadPlanes(buf, s, pt, x);
  ForChannelTiles<T>(s.out_h() * s.out_w(), s.out_c / kLanes<T>,
                     [&](auto PB, auto CV, int p0, int c0) {
                       ChannelTile<T, PB.value, CV.value>(s, pt, padded, wt, b, p0, c0, y, relu);
                     });
}

// ---- Backward across channels ------------------------------------------------
//
// Kernels with packets along channels: the weight gradient of every shape
// whose output channels are whole packets, and the input gradient of the
// narrow-row shapes the channel-vectorised forward serves (the 4x4 last
// layer: 16 positions per image, so im2col's per-image products are 32 x
// 288 x 16 and spend their time packing).
//
// Weight gradient: dwT [Cin*k*k, Cout] (the transpose of dW, per chunk of
// images) += x[c, iy, ix] dyT[p, co-packet] for every position p, from dy
// transposed per image to dyT [Ho*Wo, Cout]. A tile of KB consecutive taps
// x CV packets of output channels sums every position in order in
// registers (from the zero-padded image: a padding input adds an exact
// zero) and adds to dwT; images are added in order, so the sums do not
// depend on the thread count. Per position a tile loads CV dy packets and
// KB broadcasts for KB x CV multiply-adds, all operands in registers: CV =
// 2, KB = 6 (12 accumulators, 2 dy packets, a broadcast: 15 of the 16 AVX2
// registers). With 3 taps x 4 packets (17 registers) GCC fed dy's packets
// to every multiply-add from memory. The first layer (3 channels, 27 taps,
// 32x32 positions) had its own kernel along rows, each tap's input a packet
// of the phase-split image: 4 channels x 3 taps, but GCC took the taps from
// memory in every multiply-add (16 loads per 12 multiply-adds), 1.5x slower
// than this one (BM_ConvLayerBackward/0).
constexpr int kGradPacketTile = 2;  // CV <= 2 packets of output channels
constexpr int kGradTapBlock = 6;    // KB <= 6 taps
static_assert(kGradTapBlock * kGradPacketTile + kGradPacketTile + 1 <= 16,
              "a weight-gradient tile must fit the 16 AVX2 registers");

template <typename T, int KB, int CV>
void ChannelGradTile(const ConvShape& s, const PaddedTaps& pt, const T* padded, const T* dyt,
                     int t0, int c0, T* dwt) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  const int wo = s.out_w(), Cout = s.out_c;
  int64_t at[KB];
  for (int t = 0; t < KB; ++t) at[t] = pt.at[t0 + t];
  P acc[KB][CV];
  for (int t = 0; t < KB; ++t) {
    for (int v = 0; v < CV; ++v) acc[t][v] = ei::pset1<P>(T(0));
  }
  for (int oy = 0; oy < s.out_h(); ++oy) {
    for (int ox = 0; ox < wo; ++ox) {
      const T* xp = padded + (int64_t{oy} * pt.wp + ox) * s.stride;
      const T* d = dyt + int64_t{oy * wo + ox} * Cout + c0;
      P dv[CV];
      for (int v = 0; v < CV; ++v) dv[v] = ei::ploadu<P>(d + v * L);
      for (int t = 0; t < KB; ++t) {
        const P xb = ei::pset1<P>(xp[at[t]]);
        for (int v = 0; v < CV; ++v) acc[t][v] = ei::pmadd(dv[v], xb, acc[t][v]);
      }
    }
  }
  for (int t = 0; t < KB; ++t) {
    T* g = dwt + int64_t{t0 + t} * Cout + c0;
    for (int v = 0; v < CV; ++v)
      ei::pstoreu(g + v * L, ei::padd(ei::ploadu<P>(g + v * L), acc[t][v]));
  }
}

// dst [cols, rows] = src [rows, cols]^T, both row-major: by L x L blocks of
// packets (Eigen's ptranspose) where both extents are whole packets, element
// by element otherwise (the strided scalar loops had been a tenth of the
// 4x4 layer's backward pass).
template <typename T>
void Transpose(int rows, int cols, const T* src, T* dst) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  if (rows % L != 0 || cols % L != 0) {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) dst[int64_t{c} * rows + r] = src[int64_t{r} * cols + c];
    }
    return;
  }
  for (int r = 0; r < rows; r += L) {
    for (int c = 0; c < cols; c += L) {
      ei::PacketBlock<P, L> block;
      for (int i = 0; i < L; ++i) block.packet[i] = ei::ploadu<P>(src + int64_t{r + i} * cols + c);
      ei::ptranspose(block);
      for (int i = 0; i < L; ++i) ei::pstoreu(dst + int64_t{c + i} * rows + r, block.packet[i]);
    }
  }
}

// dyT [Ho*Wo, Cout] of one image's dy [Cout, Ho*Wo], in a per-thread buffer.
template <typename T>
const T* TransposeDy(Buffers<T>& buf, const ConvShape& s, const T* dy) {
  const int hw = s.out_h() * s.out_w();
  T* dyt = buf.Get(Role::kConvDyT, size_t(hw) * s.out_c);
  Transpose(s.out_c, hw, dy, dyt);
  return dyt;
}

// dwt [Cin*k*k, Cout] += the weight gradient of one image.
template <typename T>
void ChannelWeightGradImage(Buffers<T>& buf, const ConvShape& s, const PaddedTaps& pt, const T* x,
                            const T* dy, T* dwt) {
  const T* padded = PadPlanes(buf, s, pt, x);
  const T* dyt = TransposeDy(buf, s, dy);
  const int packets = s.out_c / kLanes<T>, K = s.col_rows();
  for (int cv = 0; cv < packets; cv += kGradPacketTile) {
    const int nv = std::min(kGradPacketTile, packets - cv), c0 = cv * kLanes<T>;
    // Tap blocks of near-equal extents (27 taps: 6, 6, 5, 5, 5).
    ForEvenBlocks(K, kGradTapBlock, [&](int t0, int kb) {
      WithExtent<kGradPacketTile>(nv, [&](auto CV) {
        WithExtent<kGradTapBlock>(kb, [&](auto KB) {
          ChannelGradTile<T, KB.value, CV.value>(s, pt, padded, dyt, t0, c0, dwt);
        });
      });
    });
  }
}

// Input gradient: dxT [H*W, Cin] (positions-major) of one image; for each
// tap (ky, kx), in that order, a tile of PB output positions (those whose
// input for the tap exists) x CV packets of input channels sums
// W[co, c, ky, kx] dy[co, p] over co in registers, over the weights
// transposed once per call to wt [k*k, Cout, Cin], and adds the result to
// the inputs the positions read. dx = dxT transposed.
constexpr int kInputGradAccumulators = 8;

template <typename T, int PB, int CV>
void ChannelInputGradTile(const ConvShape& s, const T* wt, const T* dy, const int* pos,
                          const int* dst, int c0, T* dxt) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  const int hw = s.out_h() * s.out_w(), Cin = s.in_c;
  P acc[PB][CV];
  for (int p = 0; p < PB; ++p) {
    for (int v = 0; v < CV; ++v) acc[p][v] = ei::pset1<P>(T(0));
  }
  for (int co = 0; co < s.out_c; ++co) {
    const T* wk = wt + int64_t{co} * Cin + c0;
    const T* d = dy + int64_t{co} * hw;
    P db[PB];
    for (int p = 0; p < PB; ++p) db[p] = ei::pset1<P>(d[pos[p]]);
    for (int v = 0; v < CV; ++v) {
      P wv = ei::ploadu<P>(wk + v * L);
      KeepInRegister(wv);
      for (int p = 0; p < PB; ++p) acc[p][v] = ei::pmadd(wv, db[p], acc[p][v]);
    }
  }
  for (int p = 0; p < PB; ++p) {
    T* g = dxt + int64_t{dst[p]} * Cin + c0;
    for (int v = 0; v < CV; ++v)
      ei::pstoreu(g + v * L, ei::padd(ei::ploadu<P>(g + v * L), acc[p][v]));
  }
}

template <typename T>
bool ChannelInputGradApplies(const ConvShape& s) {
  return s.in_c % kLanes<T> == 0;
}

// dx [Cin, H, W] (overwritten) of one image; wt as above.
template <typename T>
void ChannelInputGradImage(Buffers<T>& buf, const ConvShape& s, const T* wt, const T* dy, T* dx) {
  const int hw = s.out_h() * s.out_w(), k = s.kernel, Cin = s.in_c;
  const int64_t in_hw = int64_t{s.in_h} * s.in_w;
  T* dxt = buf.Get(Role::kConvDxT, size_t(in_hw) * Cin);
  std::fill_n(dxt, in_hw * Cin, T(0));
  // The tap's output positions and their inputs.
  std::vector<int>&pos = buf.Ints(Role::kConvTapOut), &dst = buf.Ints(Role::kConvTapIn);
  pos.resize(hw), dst.resize(hw);
  const int packets = Cin / kLanes<T>;
  for (int ky = 0; ky < k; ++ky) {
    for (int kx = 0; kx < k; ++kx) {
      int n = 0;
      for (int oy = 0; oy < s.out_h(); ++oy) {
        const int iy = oy * s.stride - s.pad + ky;
        if (iy < 0 || iy >= s.in_h) continue;
        for (int ox = 0; ox < s.out_w(); ++ox) {
          const int ix = ox * s.stride - s.pad + kx;
          if (ix < 0 || ix >= s.in_w) continue;
          pos[n] = oy * s.out_w() + ox, dst[n] = iy * s.in_w + ix, ++n;
        }
      }
      const T* wk = wt + int64_t{ky * k + kx} * s.out_c * Cin;
      ForChannelTiles<T, kInputGradAccumulators>(n, packets, [&](auto PB, auto CV, int p0, int c0) {
        ChannelInputGradTile<T, PB.value, CV.value>(s, wk, dy, pos.data() + p0, dst.data() + p0, c0,
                                                    dxt);
      });
    }
  }
  Transpose(static_cast<int>(in_hw), Cin, dxt, dx);
}

// Per-channel sums of dy [Cout, HoWo] added to db: packet partial sums in
// position order, reduced across lanes in a fixed order (a scalar chain over
// the 1024 positions of the first layer was a fifth of its backward pass).
template <typename T>
void AddRowSums(int rows, int n, const T* x, T* sums) {
  using P = Packet<T>;
  namespace ei = Eigen::internal;
  constexpr int L = kLanes<T>;
  for (int r = 0; r < rows; ++r) {
    const T* row = x + int64_t{r} * n;
    P acc[4] = {ei::pset1<P>(T(0)), ei::pset1<P>(T(0)), ei::pset1<P>(T(0)), ei::pset1<P>(T(0))};
    int j = 0;
    for (; j + 4 * L <= n; j += 4 * L) {
      for (int u = 0; u < 4; ++u) acc[u] = ei::padd(acc[u], ei::ploadu<P>(row + j + u * L));
    }
    for (; j + L <= n; j += L) acc[0] = ei::padd(acc[0], ei::ploadu<P>(row + j));
    T total = ei::predux(ei::padd(ei::padd(acc[0], acc[1]), ei::padd(acc[2], acc[3])));
    for (; j < n; ++j) total += row[j];
    sums[r] += total;
  }
}

}  // namespace

template <typename T>
bool ConvForwardIsDirect(const ConvShape& s) {
  return s.out_w() % kLanes<T> == 0;
}

template <typename T>
void Conv2dForward(const Threads& th, Workspace<T>* ws, const ConvShape& s, int N, const T* w,
                   const T* b, const T* x, T* y, bool relu) {
  if (!ConvForwardIsDirect<T>(s)) {
    if (!ChannelDirectApplies<T>(s)) return Conv2dForwardIm2Col(th, ws, s, N, w, b, x, y, relu);
    const int K = s.col_rows();
    std::vector<T> wt(size_t(K) * s.out_c);
    for (int co = 0; co < s.out_c; ++co) {
      for (int kk = 0; kk < K; ++kk) wt[size_t(kk) * s.out_c + co] = w[int64_t{co} * K + kk];
    }
    const PaddedTaps taps(s);
    th.For(N, [&](int64_t i) {
      ChannelDirectImage(ws->ThisThread(), s, taps, wt.data(), b, x + i * s.in_size(),
                         y + i * s.out_size(), relu);
    });
    return;
  }
  th.For(N, [&](int64_t i) {
    DirectConvImage(ws->ThisThread(), s, w, b, x + i * s.in_size(), y + i * s.out_size(), relu);
  });
}

template <typename T>
void Conv2dForwardIm2Col(const Threads& th, Workspace<T>* ws, const ConvShape& s, int N, const T* w,
                         const T* b, const T* x, T* y, bool relu) {
  const int hw = s.out_h() * s.out_w();
  th.For(N, [&](int64_t i) {
    Buffers<T>& buf = ws->ThisThread();
    T* col = buf.Get(Role::kConvCol, size_t(s.col_rows()) * hw);
    Im2Col(buf, s, x + i * s.in_size(), col);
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
void Conv2dBackward(const Threads& th, Workspace<T>* ws, const ConvShape& s, int N, const T* w,
                    const T* x, const T* y, T* dy, T* dx, T* dw, T* db, bool relu) {
  const int hw = s.out_h() * s.out_w(), K = s.col_rows();
  const int chunks = (N + kGradChunk - 1) / kGradChunk;
  const bool params = dw != nullptr || db != nullptr;
  // Which kernel computes each part (conv.h): the weight gradient of whole
  // packets of output channels the channel kernel, the input gradient of
  // rows of whole packets the direct one, of narrow rows with whole packets
  // of input channels the channel one; the rest im2col's products.
  const bool rows = ConvForwardIsDirect<T>(s);
  const bool channel_dw = ChannelDirectApplies<T>(s);
  const bool channel_dx = !rows && ChannelInputGradApplies<T>(s);
  const bool im2col = (params && !channel_dw) || (dx && !rows && !channel_dx);
  std::optional<PaddedTaps> taps;  // for channel_dw
  if (channel_dw) taps.emplace(s);
  std::vector<T> wt;  // [k*k, Cout, Cin] for channel_dx
  if (dx && channel_dx) {
    const int kk = s.kernel * s.kernel;
    wt.resize(size_t(K) * s.out_c);
    for (int co = 0; co < s.out_c; ++co) {
      for (int c = 0; c < s.in_c; ++c) {
        for (int t = 0; t < kk; ++t) {
          wt[(size_t(t) * s.out_c + co) * s.in_c + c] = w[int64_t{co} * K + c * kk + t];
        }
      }
    }
  }
  // Per-chunk partial [dw | db], summed in chunk order below.
  const int64_t part = s.weight_size() + s.out_c;
  // The call's buffer, reused between calls (a fresh multi-MB buffer costs
  // page faults); the pieces below write their own chunk's part of it.
  auto& partial = ws->caller().Vector(Role::kConvPartials);
  partial.assign(params ? size_t(chunks) * part : 0, T(0));
  T* const partials = partial.data();
  th.For(chunks, [&](int64_t chunk) {
    Buffers<T>& buf = ws->ThisThread();
    T* col = im2col ? buf.Get(Role::kConvCol, size_t(K) * hw) : nullptr;
    T* pw = params ? partials + chunk * part : nullptr;
    // The chunk's dW^T [K, Cout] on the channel path.
    T* dwt = nullptr;
    if (params && channel_dw) {
      dwt = buf.Get(Role::kConvGradT, size_t(K) * s.out_c);
      std::fill_n(dwt, size_t(K) * s.out_c, T(0));
    }
    const int end = std::min<int>(N, (chunk + 1) * kGradChunk);
    for (int i = chunk * kGradChunk; i < end; ++i) {
      T* dyi = dy + int64_t{i} * s.out_size();
      const T* xi = x + int64_t{i} * s.in_size();
      if (relu) ReluBackward<T>(s.out_size(), y + int64_t{i} * s.out_size(), dyi);
      if (params) {
        if (channel_dw) {
          ChannelWeightGradImage(buf, s, *taps, xi, dyi, dwt);
        } else {
          Im2Col(buf, s, xi, col);
          // dW[Cout, CKK] += dy[Cout, HoWo] col[CKK, HoWo]^T
          Gemm<T>(nullptr, false, true, s.out_c, K, hw, dyi, hw, col, hw, pw, K, true);
        }
        AddRowSums(s.out_c, hw, dyi, pw + s.weight_size());
      }
      if (dx) {
        T* dxi = dx + int64_t{i} * s.in_size();
        if (rows) {
          DirectInputGradImage(buf, s, w, dyi, dxi);
        } else if (channel_dx) {
          ChannelInputGradImage(buf, s, wt.data(), dyi, dxi);
        } else {
          // dcol[CKK, HoWo] = W[Cout, CKK]^T dy[Cout, HoWo]
          GemmTN<T>(nullptr, K, hw, s.out_c, w, dyi, col, false);
          Col2Im(s, col, dxi);
        }
      }
    }
    if (dwt) {
      for (int co = 0; co < s.out_c; ++co) {
        for (int kk = 0; kk < K; ++kk) pw[int64_t{co} * K + kk] += dwt[int64_t{kk} * s.out_c + co];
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

// The argument is a type, which cannot be parenthesised.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define BUDVLN_INSTANTIATE_CONV(T)                                                                \
  template void Conv2dForward<T>(const Threads&, Workspace<T>*, const ConvShape&, int, const T*,  \
                                 const T*, const T*, T*, bool);                                   \
  template bool ConvForwardIsDirect<T>(const ConvShape&);                                         \
  template void Conv2dForwardIm2Col<T>(const Threads&, Workspace<T>*, const ConvShape&, int,      \
                                       const T*, const T*, const T*, T*, bool);                   \
  template void Conv2dBackward<T>(const Threads&, Workspace<T>*, const ConvShape&, int, const T*, \
                                  const T*, const T*, T*, T*, T*, T*, bool);

// NOLINTEND(bugprone-macro-parentheses)

BUDVLN_INSTANTIATE_CONV(float)
BUDVLN_INSTANTIATE_CONV(double)

}  // namespace budvln::model
