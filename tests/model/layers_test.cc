// Finite-difference checks (double precision) of every layer's backward pass.
#include "model/layers.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "model/conv.h"
#include "model/gru.h"
#include "model_testing.h"

namespace budvln::model {
namespace {

using testing::ExpectGradient;
using testing::RandomVector;

// loss = <out, R> for a fixed random R, so d loss / d out = R.
double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

TEST(GradientCheckTest, DetectsAWrongGradient) {
  std::vector<double> x = {0.5, -1.0};
  const std::vector<double> wrong = {2 * 0.5 * 1.001, -2.0};  // d/dx sum x^2, first one off
  auto loss = [&] { return x[0] * x[0] + x[1] * x[1]; };
  EXPECT_NONFATAL_FAILURE(ExpectGradient("x", x.data(), 2, wrong.data(), loss), "analytic");
}

TEST(LinearTest, GradientsWithLoraMatchFiniteDifferences) {
  Rng rng(1);
  const int M = 5, in = 7, out = 6, r = 3;
  auto w = RandomVector(&rng, out * in), b = RandomVector(&rng, out);
  auto a = RandomVector(&rng, r * in), bb = RandomVector(&rng, out * r);
  auto x = RandomVector(&rng, M * in), R = RandomVector(&rng, M * out);
  LinearParams<double> p{in, out, w.data(), b.data(), r, 0.7, a.data(), bb.data()};
  auto loss = [&] {
    std::vector<double> y(M * out);
    LinearForward<double>(nullptr, p, M, x.data(), y.data());
    return Dot(y, R);
  };
  std::vector<double> dx(M * in), dw(out * in, 0), db(out, 0), da(r * in, 0), dbb(out * r, 0);
  LinearBackwardInput<double>(nullptr, p, M, R.data(), dx.data());
  LinearBackwardParams<double>(nullptr, p, {dw.data(), db.data(), da.data(), dbb.data()}, M,
                               x.data(), R.data());
  ExpectGradient("dx", x.data(), x.size(), dx.data(), loss);
  ExpectGradient("dw", w.data(), w.size(), dw.data(), loss);
  ExpectGradient("db", b.data(), b.size(), db.data(), loss);
  ExpectGradient("dA", a.data(), a.size(), da.data(), loss);
  ExpectGradient("dB", bb.data(), bb.size(), dbb.data(), loss);
}

TEST(LinearTest, InputGradientFromAColumnLeavesTheColumnsBeforeIt) {
  Rng rng(4);
  const int M = 5, in = 9, out = 6, r = 2, first = 4;
  auto w = RandomVector(&rng, out * in), a = RandomVector(&rng, r * in);
  auto bb = RandomVector(&rng, out * r), dy = RandomVector(&rng, M * out);
  LinearParams<double> p{in, out, w.data(), nullptr, r, 0.7, a.data(), bb.data()};
  std::vector<double> full(M * in), part(M * in, -3.0);
  LinearBackwardInput<double>(nullptr, p, M, dy.data(), full.data());
  LinearBackwardInputFrom<double>(nullptr, p, first, M, dy.data(), part.data());
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j < in; ++j) {
      if (j < first) {
        EXPECT_EQ(part[i * in + j], -3.0) << i << "," << j;
      } else {
        EXPECT_NEAR(part[i * in + j], full[i * in + j], 1e-12) << i << "," << j;
      }
    }
  }
  // Accumulating adds to what is there.
  LinearBackwardInputFrom<double>(nullptr, p, first, M, dy.data(), part.data(), true);
  EXPECT_NEAR(part[2 * in + first], 2 * full[2 * in + first], 1e-12);
  EXPECT_EQ(part[2 * in + first - 1], -3.0);
}

TEST(LinearTest, ParallelTilesEqualSerial) {
  Rng rng(2);
  const int M = 300, in = 64, out = 300;
  std::vector<float> w(out * in), x(M * in);
  for (auto& v : w) v = static_cast<float>(rng.Uniform(-1, 1));
  for (auto& v : x) v = static_cast<float>(rng.Uniform(-1, 1));
  LinearParams<float> p{in, out, w.data(), nullptr};
  std::vector<float> y1(M * out), y2(M * out);
  Threads two(2);
  LinearForward<float>(nullptr, p, M, x.data(), y1.data());
  LinearForward<float>(&two, p, M, x.data(), y2.data());
  EXPECT_EQ(y1, y2);
  // And against a plain dot product.
  double ref = 0;
  for (int k = 0; k < in; ++k) ref += double(x[7 * in + k]) * w[11 * in + k];
  EXPECT_NEAR(y1[7 * out + 11], ref, 1e-4);
}

TEST(EmbeddingTest, BackwardAddsRowsOfRepeatedIds) {
  Rng rng(3);
  const int rows = 5, dim = 4, M = 6;
  auto table = RandomVector(&rng, rows * dim), R = RandomVector(&rng, M * dim);
  const int ids[M] = {0, 3, 3, 1, 4, 3};
  auto loss = [&] {
    std::vector<double> y(M * dim);
    EmbeddingForward<double>(table.data(), dim, M, ids, y.data());
    return Dot(y, R);
  };
  std::vector<double> dt(rows * dim, 0);
  EmbeddingBackward<double>(dim, M, ids, R.data(), dt.data());
  ExpectGradient("dtable", table.data(), table.size(), dt.data(), loss);
  EXPECT_EQ(dt[2 * dim], 0.0);  // row 2 never looked up
}

TEST(LayerNormTest, GradientsMatchFiniteDifferences) {
  Rng rng(4);
  const int M = 4, D = 9;
  auto x = RandomVector(&rng, M * D, 2.0), g = RandomVector(&rng, D), be = RandomVector(&rng, D);
  auto R = RandomVector(&rng, M * D);
  std::vector<double> y(M * D), mean(M), rstd(M);
  auto loss = [&] {
    LayerNormForward<double>(M, D, x.data(), g.data(), be.data(), y.data(), mean.data(),
                             rstd.data());
    return Dot(y, R);
  };
  loss();
  std::vector<double> dx(M * D), dg(D, 0), db(D, 0);
  LayerNormBackward<double>(M, D, x.data(), g.data(), mean.data(), rstd.data(), R.data(), dx.data(),
                            dg.data(), db.data());
  ExpectGradient("dx", x.data(), x.size(), dx.data(), loss);
  ExpectGradient("dgamma", g.data(), g.size(), dg.data(), loss);
  ExpectGradient("dbeta", be.data(), be.size(), db.data(), loss);
  // Normalised rows: mean 0, variance 1 before the affine part.
  for (int j = 0; j < D; ++j) g[j] = 1, be[j] = 0;
  loss();
  double mu = 0, var = 0;
  for (int j = 0; j < D; ++j) mu += y[j];
  for (int j = 0; j < D; ++j) var += (y[j] - mu / D) * (y[j] - mu / D);
  EXPECT_NEAR(mu / D, 0.0, 1e-12);
  EXPECT_NEAR(var / D, 1.0, 1e-3);
}

TEST(ReluTest, ForwardAndBackward) {
  std::vector<double> x = {-2, -0.5, 0.5, 3};
  ReluForward<double>(4, x.data());
  EXPECT_EQ(x, (std::vector<double>{0, 0, 0.5, 3}));
  std::vector<double> dy = {1, 2, 3, 4};
  ReluBackward<double>(4, x.data(), dy.data());
  EXPECT_EQ(dy, (std::vector<double>{0, 0, 3, 4}));
}

TEST(SoftmaxTest, GradientsAndTemperature) {
  Rng rng(5);
  const int n = 6;
  auto x = RandomVector(&rng, n, 3.0), R = RandomVector(&rng, n);
  auto sm_loss = [&] {
    std::vector<double> p(n);
    Softmax<double>(n, x.data(), 1.0, p.data());
    return Dot(p, R);
  };
  auto lsm_loss = [&] {
    std::vector<double> p(n);
    LogSoftmax<double>(n, x.data(), 1.0, p.data());
    return Dot(p, R);
  };
  std::vector<double> p(n), lp(n), dx(n);
  Softmax<double>(n, x.data(), 1.0, p.data());
  SoftmaxBackward<double>(n, p.data(), R.data(), dx.data());
  ExpectGradient("softmax dx", x.data(), n, dx.data(), sm_loss);
  LogSoftmax<double>(n, x.data(), 1.0, lp.data());
  LogSoftmaxBackward<double>(n, lp.data(), R.data(), dx.data());
  ExpectGradient("log_softmax dx", x.data(), n, dx.data(), lsm_loss);
  // Temperature: softmax(x / t); log_softmax consistent with softmax.
  std::vector<double> pt(n), lpt(n), xs(n);
  for (int j = 0; j < n; ++j) xs[j] = x[j] / 0.4;
  Softmax<double>(n, x.data(), 0.4, pt.data());
  Softmax<double>(n, xs.data(), 1.0, p.data());
  LogSoftmax<double>(n, x.data(), 0.4, lpt.data());
  for (int j = 0; j < n; ++j) {
    EXPECT_NEAR(pt[j], p[j], 1e-12);
    EXPECT_NEAR(std::exp(lpt[j]), pt[j], 1e-12);
  }
}

TEST(AttentionTest, GradientsMatchFiniteDifferences) {
  Rng rng(6);
  const int n = 5, d = 4, dv = 3;
  auto q = RandomVector(&rng, d), k = RandomVector(&rng, n * d), v = RandomVector(&rng, n * dv);
  auto R = RandomVector(&rng, dv);
  std::vector<double> p(n), ctx(dv);
  auto loss = [&] {
    AttentionForward<double>(n, d, dv, q.data(), k.data(), v.data(), p.data(), ctx.data());
    return Dot(ctx, R);
  };
  loss();
  double psum = 0;
  for (double x : p) psum += x;
  EXPECT_NEAR(psum, 1.0, 1e-12);
  std::vector<double> dq(d), dk(n * d, 0), dvv(n * dv, 0), scratch(n);
  AttentionBackward<double>(n, d, dv, q.data(), k.data(), v.data(), p.data(), R.data(), dq.data(),
                            dk.data(), dvv.data(), scratch.data());
  ExpectGradient("dq", q.data(), d, dq.data(), loss);
  ExpectGradient("dkeys", k.data(), k.size(), dk.data(), loss);
  ExpectGradient("dvalues", v.data(), v.size(), dvv.data(), loss);
}

// Every output of Conv2dForward<double> against the definition (padding
// included), within 1e-12.
void ExpectConvMatchesDefinition(const ConvShape& s, int N, const std::vector<double>& w,
                                 const std::vector<double>& b, const std::vector<double>& x) {
  Workspace<double> ws;
  std::vector<double> y(N * s.out_size());
  Conv2dForward<double>(SerialThreads(), &ws, s, N, w.data(), b.data(), x.data(), y.data(), false);
  const int k = s.kernel;
  for (int img = 0; img < N; ++img)
    for (int oc = 0; oc < s.out_c; ++oc)
      for (int oy = 0; oy < s.out_h(); ++oy)
        for (int ox = 0; ox < s.out_w(); ++ox) {
          double ref = b[oc];
          for (int c = 0; c < s.in_c; ++c)
            for (int ky = 0; ky < k; ++ky)
              for (int kx = 0; kx < k; ++kx) {
                const int iy = oy * s.stride - s.pad + ky, ix = ox * s.stride - s.pad + kx;
                if (iy < 0 || iy >= s.in_h || ix < 0 || ix >= s.in_w) continue;
                ref += w[((oc * s.in_c + c) * k + ky) * k + kx] *
                       x[img * s.in_size() + (c * s.in_h + iy) * s.in_w + ix];
              }
          ASSERT_NEAR(y[img * s.out_size() + (oc * s.out_h() + oy) * s.out_w() + ox], ref, 1e-12)
              << "k=" << k << " stride=" << s.stride << " pad=" << s.pad << " at " << oc << ","
              << oy << "," << ox;
        }
}

// The backward pass against finite differences of the forward (`checks`
// entries of dx and dw each).
void ExpectConvGradients(const char* what, const ConvShape& s, int N, std::vector<double>& w,
                         std::vector<double>& b, std::vector<double>& x,
                         const std::vector<double>& R, bool relu = true, int checks = 20) {
  Workspace<double> ws;
  std::vector<double> y(N * s.out_size());
  auto loss = [&] {
    Conv2dForward<double>(SerialThreads(), &ws, s, N, w.data(), b.data(), x.data(), y.data(), relu);
    return Dot(y, R);
  };
  loss();
  std::vector<double> dy = R, dx(x.size()), dw(w.size(), 0), db(b.size(), 0);
  Conv2dBackward<double>(SerialThreads(), &ws, s, N, w.data(), x.data(), y.data(), dy.data(),
                         dx.data(), dw.data(), db.data(), relu);
  ExpectGradient((std::string(what) + " dx").c_str(), x.data(), x.size(), dx.data(), loss, checks);
  ExpectGradient((std::string(what) + " dw").c_str(), w.data(), w.size(), dw.data(), loss, checks);
  ExpectGradient((std::string(what) + " db").c_str(), b.data(), b.size(), db.data(), loss);
}

TEST(ConvTest, GradientsMatchFiniteDifferences) {
  Workspace<double> ws;
  Rng rng(7);
  ConvShape s;
  s.in_c = 2, s.in_h = 7, s.in_w = 6, s.out_c = 3, s.kernel = 3, s.stride = 2, s.pad = 1;
  const int N = 3;
  auto w = RandomVector(&rng, s.weight_size()), b = RandomVector(&rng, s.out_c);
  auto x = RandomVector(&rng, N * s.in_size()), R = RandomVector(&rng, N * s.out_size());
  for (bool relu : {false, true}) ExpectConvGradients("conv", s, N, w, b, x, R, relu, 40);
  // Every output against the definition, for several kernel/stride/padding
  // combinations (edges included).
  for (auto [k, st, pad] : {std::tuple{3, 2, 1}, {4, 2, 2}, {3, 1, 1}, {5, 3, 2}, {1, 1, 0}}) {
    ConvShape q = s;
    q.kernel = k, q.stride = st, q.pad = pad;
    auto wq = RandomVector(&rng, q.weight_size());
    ExpectConvMatchesDefinition(q, N, wq, b, x);
    // And the backward pass of the same shape.
    std::vector<double> yy(N * q.out_size()), R2 = RandomVector(&rng, N * q.out_size());
    auto loss = [&] {
      Conv2dForward<double>(SerialThreads(), &ws, q, N, wq.data(), b.data(), x.data(), yy.data(),
                            false);
      return Dot(yy, R2);
    };
    std::vector<double> dy = R2, dx(x.size()), dw(wq.size(), 0);
    Conv2dBackward<double>(SerialThreads(), &ws, q, N, wq.data(), x.data(), nullptr, dy.data(),
                           dx.data(), dw.data(), nullptr, false);
    ExpectGradient("conv dx", x.data(), x.size(), dx.data(), loss, 20);
    ExpectGradient("conv dw", wq.data(), wq.size(), dw.data(), loss, 20);
  }
}

// Shapes whose output rows are 16 wide take the direct convolution (16 is a
// whole number of packets of doubles and floats on AVX2 and AVX-512): every
// output against the definition, padding rows and columns included, then the
// backward pass against finite differences of that forward (the direct
// input gradient; the weight gradient of 8 channels takes the channel
// kernel where they are whole packets, im2col's product on AVX-512).
TEST(ConvTest, DirectConvolutionMatchesTheDefinitionAndItsGradient) {
  Rng rng(9);
  struct Case {
    int in_c, in_h, in_w, kernel, stride, pad;
  };
  for (const Case& k :
       {Case{3, 20, 32, 3, 2, 1}, Case{3, 9, 16, 3, 1, 1}, Case{3, 11, 32, 5, 2, 2},
        Case{1, 11, 32, 5, 2, 2}, Case{3, 5, 16, 1, 1, 0}, Case{3, 4, 33, 3, 2, 0}}) {
    ConvShape s;
    s.in_c = k.in_c, s.in_h = k.in_h, s.in_w = k.in_w, s.out_c = 8;
    s.kernel = k.kernel, s.stride = k.stride, s.pad = k.pad;
    ASSERT_EQ(s.out_w() % 16, 0);
    ASSERT_TRUE(ConvForwardIsDirect<double>(s));
    ASSERT_TRUE(ConvForwardIsDirect<float>(s));
    const int N = 2;
    auto w = RandomVector(&rng, s.weight_size()), b = RandomVector(&rng, s.out_c);
    auto x = RandomVector(&rng, N * s.in_size());
    ExpectConvMatchesDefinition(s, N, w, b, x);
    ExpectConvGradients("direct conv", s, N, w, b, x, RandomVector(&rng, N * s.out_size()));
  }
}

// Rows narrower than a packet but output channels in whole packets (16: of
// doubles and floats on AVX2 and AVX-512) take the channel-vectorised direct
// path, forward and weight gradient, and with 16 input channels the
// channel-vectorised input gradient too: outputs against the definition
// (ragged position tiles, padding rows at both ends) and the backward pass
// against finite differences.
TEST(ConvTest, ChannelDirectConvolutionMatchesTheDefinitionAndItsGradient) {
  Rng rng(11);
  for (auto [in_c, in_h, in_w, kernel, stride, pad] : {std::tuple{5, 8, 8, 3, 2, 1},
                                                       {5, 5, 6, 3, 1, 1},
                                                       {5, 7, 5, 3, 2, 1},
                                                       {5, 3, 3, 1, 1, 0},
                                                       {16, 9, 6, 3, 2, 1},
                                                       {16, 7, 5, 3, 2, 1},
                                                       {16, 5, 6, 5, 2, 2}}) {
    // 16 output channels: tiles of 2 packets (and 4 of doubles on AVX2); 4:
    // of one packet of doubles on AVX2 (im2col's path on AVX-512).
    for (int out_c : {16, 4}) {
      ConvShape s;
      s.in_c = in_c, s.in_h = in_h, s.in_w = in_w, s.out_c = out_c;
      s.kernel = kernel, s.stride = stride, s.pad = pad;
      ASSERT_NE(s.out_w() % 8, 0);
      // (The 16-channel shapes are never the row path, whatever the packet width.)
      if (in_c == 16) {
        ASSERT_FALSE(ConvForwardIsDirect<double>(s));
      }
      const int N = 2;
      auto w = RandomVector(&rng, s.weight_size()), b = RandomVector(&rng, s.out_c);
      auto x = RandomVector(&rng, N * s.in_size()), R = RandomVector(&rng, N * s.out_size());
      ExpectConvMatchesDefinition(s, N, w, b, x);
      ExpectConvGradients("channel conv", s, N, w, b, x, R);
    }
  }
}

// In float, on the default CNN's layers: the direct path and im2col + Gemm
// agree to rounding (they sum in different orders), and the direct path's
// output for an image does not depend on the other images or the threads.
TEST(ConvTest, DirectConvolutionAgreesWithIm2ColOnTheDefaultLayers) {
  Workspace<float> ws;
  Rng rng(10);
  ConvShape s;  // 3 x 64 x 64 -> 16 x 32 x 32, then 32 channels, halving
  int direct_layers = 0;
  for (int l = 0; l < 4; ++l) {
    const int N = 5;
    std::vector<float> w(s.weight_size()), b(s.out_c), x(N * s.in_size());
    for (auto& v : w) v = static_cast<float>(rng.Uniform(-0.2, 0.2));
    for (auto& v : b) v = static_cast<float>(rng.Uniform(-0.1, 0.1));
    for (auto& v : x) v = static_cast<float>(rng.Uniform(0, 1));
    std::vector<float> direct(N * s.out_size()), ref(direct.size()), two(direct.size());
    std::vector<float> one(s.out_size());
    Conv2dForward<float>(SerialThreads(), &ws, s, N, w.data(), b.data(), x.data(), direct.data(),
                         true);
    Conv2dForwardIm2Col<float>(SerialThreads(), &ws, s, N, w.data(), b.data(), x.data(), ref.data(),
                               true);
    Threads th(2);
    Conv2dForward<float>(th, &ws, s, N, w.data(), b.data(), x.data(), two.data(), true);
    Conv2dForward<float>(SerialThreads(), &ws, s, 1, w.data(), b.data(), x.data() + 3 * s.in_size(),
                         one.data(), true);
    for (size_t i = 0; i < direct.size(); ++i) {
      ASSERT_NEAR(direct[i], ref[i], 1e-5f * (1 + std::abs(ref[i]))) << "layer " << l << " " << i;
    }
    EXPECT_EQ(direct, two) << "layer " << l;
    EXPECT_TRUE(std::equal(one.begin(), one.end(), direct.begin() + 3 * s.out_size()))
        << "layer " << l;
    direct_layers += ConvForwardIsDirect<float>(s);
    ConvShape next;
    next.in_c = s.out_c, next.in_h = s.out_h(), next.in_w = s.out_w(), next.out_c = 32;
    s = next;
  }
  EXPECT_GE(direct_layers, 2);  // 32- and 16-wide rows at least, whatever the SIMD width
  // (conv3's 4-wide rows take the channel-vectorised path, checked above too)
}

// The backward pass sums the weight gradient in chunks of images: with a
// full and a partial chunk it must give each image's dx and the sum of every
// image's dw / db as one image at a time does.
// (On im2col's path and on the channel path, which sums a chunk's weight
// gradient transposed.)
TEST(ConvTest, BackwardOfManyImagesEqualsOneImageAtATime) {
  Workspace<double> ws;
  Rng rng(8);
  ConvShape im2col, channels;
  im2col.in_c = 2, im2col.in_h = 24, im2col.in_w = 24, im2col.out_c = 3;
  channels.in_c = 16, channels.in_h = 6, channels.in_w = 6, channels.out_c = 16;  // 3x3 out
  for (const ConvShape& s : {im2col, channels}) {
    const int N = 37;  // a chunk of 32 and one of 5
    auto w = RandomVector(&rng, s.weight_size());
    auto x = RandomVector(&rng, N * s.in_size()), dy = RandomVector(&rng, N * s.out_size());
    std::vector<double> dx(x.size()), dw(w.size(), 0), db(s.out_c, 0);
    std::vector<double> dy_all = dy;
    Conv2dBackward<double>(SerialThreads(), &ws, s, N, w.data(), x.data(), nullptr, dy_all.data(),
                           dx.data(), dw.data(), db.data(), false);
    std::vector<double> dx1(s.in_size()), dw1(w.size(), 0), db1(s.out_c, 0);
    for (int i = 0; i < N; ++i) {
      std::vector<double> dyi(dy.begin() + i * s.out_size(), dy.begin() + (i + 1) * s.out_size());
      Conv2dBackward<double>(SerialThreads(), &ws, s, 1, w.data(), x.data() + i * s.in_size(),
                             nullptr, dyi.data(), dx1.data(), dw1.data(), db1.data(), false);
      for (int64_t j = 0; j < s.in_size(); ++j) {
        ASSERT_NEAR(dx[i * s.in_size() + j], dx1[j], 1e-12) << "image " << i << " element " << j;
      }
    }
    for (size_t j = 0; j < dw.size(); ++j) EXPECT_NEAR(dw[j], dw1[j], 1e-10) << j;
    for (int c = 0; c < s.out_c; ++c) EXPECT_NEAR(db[c], db1[c], 1e-10) << c;
  }
}

// One Workspace serves calls of any shape in turn: its buffers (the zero
// padded ones too, zeroed again for each new shape) give bitwise the results
// of a fresh Workspace, on the direct, channel and im2col paths, forward and
// backward, on one thread and on two.
TEST(ConvTest, AWorkspaceReusedAcrossShapesGivesTheResultsOfAFreshOne) {
  Rng rng(12);
  ConvShape direct;  // 3 x 64 x 64 -> 16 x 32 x 32: rows of whole packets
  ConvShape wide = direct;
  wide.kernel = 5, wide.pad = 2;  // the same rows, wider margins
  ConvShape channel;              // 4-wide rows, 32 channels
  channel.in_c = 16, channel.in_h = 8, channel.in_w = 8, channel.out_c = 32;
  ConvShape im2col;  // 3 channels out: neither direct path
  im2col.in_c = 2, im2col.in_h = 7, im2col.in_w = 6, im2col.out_c = 3;
  Threads two(2);
  Workspace<float> shared;
  const auto random = [&](int64_t n) {
    std::vector<float> v(n);
    for (auto& e : v) e = static_cast<float>(rng.Uniform(-1, 1));
    return v;
  };
  for (int round = 0; round < 2; ++round) {
    for (const ConvShape& s : {direct, channel, wide, im2col, direct}) {
      for (const Threads* th : {&SerialThreads(), static_cast<const Threads*>(&two)}) {
        const int N = 3;
        const auto w = random(s.weight_size()), b = random(s.out_c), x = random(N * s.in_size());
        const auto dy = random(N * s.out_size());
        struct Out {
          std::vector<float> y, dy, dx, dw, db;
        };
        const auto run = [&](Workspace<float>* ws) {
          Out o{std::vector<float>(N * s.out_size()), dy, std::vector<float>(x.size()),
                std::vector<float>(w.size(), 0.f), std::vector<float>(s.out_c, 0.f)};
          Conv2dForward<float>(*th, ws, s, N, w.data(), b.data(), x.data(), o.y.data(), true);
          Conv2dBackward<float>(*th, ws, s, N, w.data(), x.data(), o.y.data(), o.dy.data(),
                                o.dx.data(), o.dw.data(), o.db.data(), true);
          return o;
        };
        Workspace<float> fresh;
        const Out a = run(&fresh), c = run(&shared);
        EXPECT_EQ(a.y, c.y) << s.in_c << "x" << s.in_w << " k" << s.kernel;
        EXPECT_EQ(a.dx, c.dx) << s.in_c << "x" << s.in_w << " k" << s.kernel;
        EXPECT_EQ(a.dw, c.dw) << s.in_c << "x" << s.in_w << " k" << s.kernel;
        EXPECT_EQ(a.db, c.db) << s.in_c << "x" << s.in_w << " k" << s.kernel;
      }
    }
  }
}

struct GruFixture {
  explicit GruFixture(Rng* rng, int in, int H, int lora_rank) {
    wih = RandomVector(rng, 3 * H * in, 0.5);
    bih = RandomVector(rng, 3 * H, 0.5);
    whh = RandomVector(rng, 3 * H * H, 0.5);
    bhh = RandomVector(rng, 3 * H, 0.5);
    la = RandomVector(rng, std::max(1, lora_rank) * H, 0.5);
    lb = RandomVector(rng, 3 * H * std::max(1, lora_rank), 0.5);
    p.in = in;
    p.hidden = H;
    p.ih = {in, 3 * H, wih.data(), bih.data()};
    p.hh = {H, 3 * H, whh.data(), bhh.data(), lora_rank, 0.5, la.data(), lb.data()};
    gwih.assign(wih.size(), 0), gbih.assign(bih.size(), 0), gwhh.assign(whh.size(), 0);
    gbhh.assign(bhh.size(), 0), gla.assign(la.size(), 0), glb.assign(lb.size(), 0);
    g.ih = {gwih.data(), gbih.data()};
    g.hh = {gwhh.data(), gbhh.data(), gla.data(), glb.data()};
  }
  std::vector<double> wih, bih, whh, bhh, la, lb, gwih, gbih, gwhh, gbhh, gla, glb;
  GruParams<double> p;
  GruGrads<double> g;
};

TEST(GruTest, BackpropThroughTimeOver60StepsMatchesFiniteDifferences) {
  Workspace<double> ws;
  Rng rng(8);
  const int Tn = 60, M = 3, in = 4, H = 5;
  GruFixture f(&rng, in, H, /*lora_rank=*/2);
  auto x = RandomVector(&rng, Tn * M * in), h0 = RandomVector(&rng, M * H);
  auto R = RandomVector(&rng, Tn * M * H);
  for (bool reverse : {false, true}) {
    GruCache<double> cache;
    std::vector<double> hs(Tn * M * H);
    auto loss = [&] {
      GruSequenceForward<double>(nullptr, f.p, Tn, M, x.data(), h0.data(), hs.data(), &cache,
                                 reverse);
      return Dot(hs, R);
    };
    loss();
    for (auto* v : {&f.gwih, &f.gbih, &f.gwhh, &f.gbhh, &f.gla, &f.glb}) {
      std::fill(v->begin(), v->end(), 0.0);
    }
    std::vector<double> dx(x.size()), dh0(h0.size());
    GruSequenceBackward<double>(nullptr, &ws, f.p, f.g, Tn, M, x.data(), h0.data(), hs.data(),
                                cache, R.data(), dx.data(), dh0.data(), reverse);
    ExpectGradient("gru dx", x.data(), x.size(), dx.data(), loss);
    ExpectGradient("gru dh0", h0.data(), h0.size(), dh0.data(), loss);
    ExpectGradient("gru dW_ih", f.wih.data(), f.wih.size(), f.gwih.data(), loss);
    ExpectGradient("gru db_ih", f.bih.data(), f.bih.size(), f.gbih.data(), loss);
    ExpectGradient("gru dW_hh", f.whh.data(), f.whh.size(), f.gwhh.data(), loss);
    ExpectGradient("gru db_hh", f.bhh.data(), f.bhh.size(), f.gbhh.data(), loss);
    ExpectGradient("gru dA_hh", f.la.data(), f.la.size(), f.gla.data(), loss);
    ExpectGradient("gru dB_hh", f.lb.data(), f.lb.size(), f.glb.data(), loss);
  }
  // The gradient reaches the first input through 60 steps.
  double first = 0;
  GruCache<double> cache;
  std::vector<double> hs(Tn * M * H), dx(x.size());
  GruSequenceForward<double>(nullptr, f.p, Tn, M, x.data(), h0.data(), hs.data(), &cache);
  std::vector<double> only_last(R.size(), 0.0);
  for (int j = 0; j < M * H; ++j) only_last[(Tn - 1) * M * H + j] = 1.0;
  GruSequenceBackward<double>(nullptr, &ws, f.p, f.g, Tn, M, x.data(), h0.data(), hs.data(), cache,
                              only_last.data(), dx.data(), nullptr);
  for (int j = 0; j < M * in; ++j) first += std::abs(dx[j]);
  EXPECT_GT(first, 0.0);
}

TEST(GruTest, SequenceEqualsRepeatedSteps) {
  Rng rng(9);
  const int Tn = 7, M = 4, in = 3, H = 6;
  GruFixture f(&rng, in, H, 0);
  auto x = RandomVector(&rng, Tn * M * in);
  GruCache<double> cache;
  std::vector<double> hs(Tn * M * H), h(M * H, 0.0), hn(M * H), gates(M * 4 * H), sc(M * 6 * H);
  GruSequenceForward<double>(nullptr, f.p, Tn, M, x.data(), nullptr, hs.data(), &cache);
  for (int t = 0; t < Tn; ++t) {
    GruStepForward<double>(nullptr, f.p, M, x.data() + t * M * in, h.data(), hn.data(),
                           gates.data(), sc.data());
    h = hn;
    for (int j = 0; j < M * H; ++j) ASSERT_EQ(h[j], hs[t * M * H + j]);
  }
}

TEST(BiGruTest, GradientsMatchFiniteDifferences) {
  Workspace<double> ws;
  Rng rng(10);
  const int n = 9, in = 4, H = 3;
  GruFixture f(&rng, in, H, 0), b(&rng, in, H, 0);
  auto x = RandomVector(&rng, n * in), R = RandomVector(&rng, n * 2 * H);
  BiGruCache<double> cache;
  std::vector<double> y(n * 2 * H);
  auto loss = [&] {
    BiGruForward<double>(nullptr, f.p, b.p, n, x.data(), y.data(), &cache);
    return Dot(y, R);
  };
  loss();
  std::vector<double> dx(x.size());
  BiGruBackward<double>(nullptr, &ws, f.p, b.p, f.g, b.g, n, x.data(), cache, R.data(), dx.data());
  ExpectGradient("bigru dx", x.data(), x.size(), dx.data(), loss);
  ExpectGradient("bigru fwd dW_hh", f.whh.data(), f.whh.size(), f.gwhh.data(), loss);
  ExpectGradient("bigru bwd dW_ih", b.wih.data(), b.wih.size(), b.gwih.data(), loss);
  ExpectGradient("bigru bwd db_hh", b.bhh.data(), b.bhh.size(), b.gbhh.data(), loss);
  // The backward direction's state at position 0 has read the whole sequence,
  // so the first output depends on the last input.
  const double keep = x[(n - 1) * in];
  BiGruForward<double>(nullptr, f.p, b.p, n, x.data(), y.data(), &cache);
  const double y0 = y[H];
  x[(n - 1) * in] = keep + 1.0;
  BiGruForward<double>(nullptr, f.p, b.p, n, x.data(), y.data(), &cache);
  EXPECT_NE(y[H], y0);
}

}  // namespace
}  // namespace budvln::model
