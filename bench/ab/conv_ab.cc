// Paired timing of two builds of model/conv.cc in one process: the current
// one and an earlier revision's (renamed *Old by bench/ab/conv_ab.sh), on the
// default CNN's four layers, forward and backward. Each repetition times
// both, in alternating order, so both see the same state of a shared host;
// the paired speedup (old time / new time of one repetition) cancels the
// drift that makes separate runs of two binaries differ by 25% here.
//
//   conv_ab [repetitions=300] [images=16]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>

#include "model/conv.h"

// The old revision's functions; conv_ab.sh says whether they take the
// caller's Workspace (revisions before model/workspace.h had none).
namespace budvln::model {
#if BUDVLN_OLD_TAKES_WORKSPACE
template <typename T>
void Conv2dForwardOld(const Threads&, Workspace<T>*, const ConvShape&, int, const T*, const T*,
                      const T*, T*, bool);
template <typename T>
void Conv2dBackwardOld(const Threads&, Workspace<T>*, const ConvShape&, int, const T*, const T*,
                       const T*, T*, T*, T*, T*, bool);
#define BUDVLN_OLD_WS &ws_old,
#else
template <typename T>
void Conv2dForwardOld(const Threads&, const ConvShape&, int, const T*, const T*, const T*, T*,
                      bool);
template <typename T>
void Conv2dBackwardOld(const Threads&, const ConvShape&, int, const T*, const T*, const T*, T*, T*,
                       T*, T*, bool);
#define BUDVLN_OLD_WS
#endif
}  // namespace budvln::model

namespace {
using namespace budvln::model;

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * double(v.size() - 1))];
}

double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Report(const char* what, int layer, double flops, const std::vector<double>& t_old,
            const std::vector<double>& t_new) {
  std::vector<double> ratio(t_old.size());
  for (size_t i = 0; i < ratio.size(); ++i) ratio[i] = t_old[i] / t_new[i];
  std::printf(
      "%-8s conv%d  GFLOP/s old %6.1f  new %6.1f  paired speedup %.3f (quartiles %.3f %.3f)\n",
      what, layer, flops / Quantile(t_old, 0.5) * 1e-9, flops / Quantile(t_new, 0.5) * 1e-9,
      Quantile(ratio, 0.5), Quantile(ratio, 0.25), Quantile(ratio, 0.75));
}
}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 300, N = argc > 2 ? std::atoi(argv[2]) : 16;
  if (reps < 1 || N < 1) {
    std::fprintf(stderr, "usage: conv_ab [repetitions >= 1] [images >= 1]\n");
    return 2;
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  const Threads& th = SerialThreads();
  Workspace<float> ws_old, ws_new;  // one each, reused as the policy reuses its own
  ConvShape s;  // the default CNN: 3 x 64 x 64, 16 then 32 channels, 3x3 stride 2
  for (int layer = 0; layer < 4; ++layer) {
    std::vector<float> x(N * s.in_size()), w(s.weight_size()), b(s.out_c);
    for (auto* v : {&x, &w, &b}) {
      for (float& e : *v) e = u(rng);
    }
    std::vector<float> y_old(N * s.out_size()), y_new(y_old.size()), dy(y_old.size());
    for (float& e : dy) e = u(rng);
    // As the policy runs it: no input gradient for the first layer.
    std::vector<float> dx(x.size()), dw(w.size()), db(b.size());
    float* dxp = layer > 0 ? dx.data() : nullptr;
    const double flops = 2.0 * double(s.macs()) * N;
    std::vector<double> fwd_old, fwd_new, bwd_old, bwd_new;
    for (int r = 0; r < reps; ++r) {
      for (int side = 0; side < 2; ++side) {
        if ((side == 0) == (r % 2 == 0)) {
          fwd_old.push_back(Seconds([&] {
            Conv2dForwardOld<float>(th, BUDVLN_OLD_WS s, N, w.data(), b.data(), x.data(),
                                    y_old.data(), true);
          }));
          bwd_old.push_back(Seconds([&] {
            Conv2dBackwardOld<float>(th, BUDVLN_OLD_WS s, N, w.data(), x.data(), nullptr, dy.data(),
                                     dxp, dw.data(), db.data(), false);
          }));
        } else {
          fwd_new.push_back(Seconds([&] {
            Conv2dForward<float>(th, &ws_new, s, N, w.data(), b.data(), x.data(), y_new.data(),
                                 true);
          }));
          bwd_new.push_back(Seconds([&] {
            Conv2dBackward<float>(th, &ws_new, s, N, w.data(), x.data(), nullptr, dy.data(), dxp,
                                  dw.data(), db.data(), false);
          }));
        }
      }
    }
    float diff = 0;
    for (size_t i = 0; i < y_old.size(); ++i) diff = std::max(diff, std::abs(y_old[i] - y_new[i]));
    Report("forward", layer, flops, fwd_old, fwd_new);
    // The backward pass: the weight gradient and (but conv0's) the input
    // gradient, each a forward's multiply-adds.
    Report("backward", layer, flops * (layer == 0 ? 1 : 2), bwd_old, bwd_new);
    std::printf("         conv%d  largest |forward old - new| %g\n", layer, diff);
    ConvShape next;
    next.in_c = s.out_c, next.in_h = s.out_h(), next.in_w = s.out_w(), next.out_c = 32;
    s = next;
  }
}
