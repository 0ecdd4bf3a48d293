// Conv2d over channel-major images (CHW, as PyTorch's NCHW), by a direct
// convolution where the shape allows it, otherwise by im2col + Gemm.
//
// im2col, per image: col [Cin*k*k, Ho*Wo] = im2col(x [Cin, H, W]); y [Cout, Ho*Wo] =
// W [Cout, Cin*k*k] col + b. Each image is one product whose shape does not
// depend on how many images are in the call, so an image gives the same
// output alone or in a batch of any size, on any number of threads.
//
// Thread safety: the functions write only their outputs and the caller's
// Workspace (one call at a time per Workspace); the batched calls run images
// concurrently on the given Threads, each piece in its thread's buffers, and
// reduce weight gradients in a fixed order.
#pragma once

#include "model/threads.h"
#include "model/workspace.h"

namespace budvln::model {

struct ConvShape {
  int in_c = 3, in_h = 64, in_w = 64;
  int out_c = 16, kernel = 3, stride = 2, pad = 1;
  int out_h() const { return (in_h + 2 * pad - kernel) / stride + 1; }
  int out_w() const { return (in_w + 2 * pad - kernel) / stride + 1; }
  int col_rows() const { return in_c * kernel * kernel; }
  int64_t in_size() const { return int64_t{in_c} * in_h * in_w; }
  int64_t out_size() const { return int64_t{out_c} * out_h() * out_w(); }
  int64_t weight_size() const { return int64_t{out_c} * col_rows(); }
  // Multiply-adds of one image's forward pass.
  int64_t macs() const { return weight_size() * out_h() * out_w(); }
  bool operator==(const ConvShape&) const = default;
};

// x [N, Cin, H, W] -> y [N, Cout, Ho, Wo]; w [Cout, Cin, k, k], b [Cout].
// With relu, y = max(conv, 0) (the backward pass then takes relu = true too).
// Layers whose output rows are whole SIMD packets (Wo a multiple of 8 floats
// on AVX2, 16 on AVX-512) run as a direct convolution over the input (no
// im2col: see conv.cc); narrower rows with whole packets of output channels
// as a direct convolution vectorised across channels; the others by im2col +
// Gemm.
template <typename T>
void Conv2dForward(const Threads& th, Workspace<T>* ws, const ConvShape& s, int N, const T* w,
                   const T* b, const T* x, T* y, bool relu);
// Whether Conv2dForward<T> runs the row-vectorised direct convolution for
// this shape (the backward pass's direct parts follow the same rule).
template <typename T>
bool ConvForwardIsDirect(const ConvShape& s);
// The same by im2col + Gemm whatever the shape: the reference the direct
// path is tested and benchmarked against.
template <typename T>
void Conv2dForwardIm2Col(const Threads& th, Workspace<T>* ws, const ConvShape& s, int N, const T* w,
                         const T* b, const T* x, T* y, bool relu);

// dy [N, Cout, Ho, Wo] (overwritten: the ReLU mask is applied in place when
// relu) -> dx [N, Cin, H, W] (overwritten; null to skip), dw [Cout, Cin*k*k]
// and db [Cout] accumulated (null when frozen). y is the forward output.
// dw takes a kernel vectorised across output channels whenever they are
// whole packets (every layer of the default CNN); dx a direct kernel for
// shapes of the row-vectorised forward, one vectorised across input
// channels for narrow rows with whole packets of them; the rest im2col's
// products. dw and db are summed per chunk of 32 images, chunks in
// order: the same for any thread count.
template <typename T>
void Conv2dBackward(const Threads& th, Workspace<T>* ws, const ConvShape& s, int N, const T* w,
                    const T* x, const T* y, T* dy, T* dx, T* dw, T* db, bool relu);

}  // namespace budvln::model
