// Policy throughput: batched inference steps/s (B = 1, 8, 32), training
// trajectory steps/s (forward + backward + AdamW, T = 50) on 1 and 2 threads,
// and the achieved GFLOP/s of each against a single-precision GEMM peak
// measured first in the same run (an Eigen 512^3 product, through the same
// Gemm the layers use). Conv and linear layers are also timed alone at the
// shapes of the policy. Peer: bench/peers/run_model_peer.sh.
//
//   build/h-model/bench/model/budvln_bench_model --benchmark_min_time=1
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iterator>
#include <string>
#include <vector>

#include "core/rng.h"
#include "model/adamw.h"
#include "model/conv.h"
#include "model/gemm.h"
#include "model/layers.h"
#include "model/policy.h"

namespace budvln::model {
namespace {

constexpr int kTokens = 30;  // about the mean R2R instruction
double g_peak_gflops = 0;    // measured in main() before the benchmarks run

double ProcessCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// items per second of CPU time of the whole process (all threads): the rate
// an uncontended machine would show for one thread, robust to other load.
void ReportCpuRate(benchmark::State& state, double cpu_seconds, double items) {
  state.counters["items_per_cpu_second"] = items / cpu_seconds;
}

std::vector<float> RandomFloats(size_t n, uint64_t seed, float lo = 0.f, float hi = 1.f) {
  Rng rng(seed);
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(rng.Uniform(lo, hi));
  return v;
}

void ReportFlops(benchmark::State& state, double flops_per_iter) {
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops_per_iter * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  // Percent of the single-precision GEMM peak of one core.
  state.counters["pct_peak"] = benchmark::Counter(flops_per_iter * 1e-9 * 100 / g_peak_gflops,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

// The machine's single-precision GEMM peak, which every pct_peak counter is
// against: best of 30 rounds of four 512^3 products, one thread, in CPU time
// (the best round is the least disturbed by other load on a shared machine),
// each one OpenBLAS call (GemmOn), the fastest product measured here: Gemm
// itself cuts such a product into row tiles of 64, each packing the whole
// B again (BM_GemmPeak, about 0.88x of it).
double MeasurePeakGflops() {
  const int n = 512;
  auto a = RandomFloats(size_t(n) * n, 1), b = RandomFloats(size_t(n) * n, 2);
  std::vector<float> c(size_t(n) * n);
  double best = 0;
  for (int round = 0; round < 31; ++round) {
    // CPU time, like the counters of the non-real-time benchmarks below.
    const double t0 = ProcessCpuSeconds();
    for (int i = 0; i < 4; ++i) {
      GemmOn<float>(GemmLibrary::kOpenBlas, false, false, n, n, n, a.data(), n, b.data(), n,
                    c.data(), n, false);
    }
    const double s = ProcessCpuSeconds() - t0;
    if (round > 0) best = std::max(best, 4 * 2.0 * n * n * n / s * 1e-9);  // round 0 warms up
  }
  return best;
}

// Gemm on n^3 (what the layers get: row tiles of 64, see MeasurePeakGflops).
void BM_GemmPeak(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto a = RandomFloats(size_t(n) * n, 1), b = RandomFloats(size_t(n) * n, 2);
  std::vector<float> c(size_t(n) * n);
  for (auto _ : state) {
    GemmNN<float>(nullptr, n, n, n, a.data(), b.data(), c.data(), false);
    benchmark::DoNotOptimize(c.data());
  }
  ReportFlops(state, 2.0 * n * n * n);
}

std::vector<int32_t> Tokens(int B, int n) {
  std::vector<int32_t> t(size_t(B) * n);
  Rng rng(3);
  for (auto& x : t) x = 1 + static_cast<int32_t>(rng.UniformInt(2000));
  return t;
}

void BM_Inference(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const Threads th(static_cast<int>(state.range(1)));
  const ModelConfig config;
  const Policy policy(config);
  auto frames = RandomFloats(size_t(B) * policy.frame_size(), 4);
  const auto tokens = Tokens(B, kTokens);
  auto s = policy.NewState(B);
  for (int b = 0; b < B; ++b) {
    policy.ResetEnv(th, &s, b, std::span<const int32_t>(tokens.data() + b * kTokens, kTokens));
  }
  std::vector<float> logits(size_t(B) * kNumActions);
  std::vector<int32_t> actions(B, 1);
  // Warm up outside the timed loop: first calls allocate and fault in pages.
  policy.Step(th, &s, {frames.data(), nullptr}, logits.data());
  policy.RecordActions(&s, actions);
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    policy.Step(th, &s, {frames.data(), nullptr}, logits.data());
    policy.RecordActions(&s, actions);
    benchmark::DoNotOptimize(logits.data());
  }
  ReportCpuRate(state, ProcessCpuSeconds() - cpu0, double(state.iterations()) * B);
  state.SetItemsProcessed(state.iterations() * B);
  ReportFlops(state, double(policy.ForwardFlopsPerStep(kTokens)) * B);
}

// Training as the learner runs it: forward over B trajectories of T = 50
// steps, backward from a given dloss/dlogits, one AdamW step; items =
// trajectory steps. `frozen`: the fine-tuning configuration (visual group
// frozen, the actors' 256-d frame features in instead of pixels).
void TrainBench(benchmark::State& state, bool frozen) {
  const int B = static_cast<int>(state.range(0)), T = 50;
  const Threads th(static_cast<int>(state.range(1)));
  const ModelConfig config;
  Policy policy(config);
  if (frozen) policy.params().SetTrainable(Group::kVisual, false);
  const size_t obs_size = frozen ? size_t(policy.feature_dim()) : size_t(policy.frame_size());
  auto obs = RandomFloats(size_t(T) * B * obs_size, 5);
  const auto tokens = Tokens(B, kTokens);
  std::vector<int32_t> lengths(B, T), actions(size_t(T) * B);
  Rng rng(6);
  for (auto& a : actions) a = static_cast<int32_t>(rng.UniformInt(kNumActions));
  StepObs<float> step_obs;
  (frozen ? step_obs.features : step_obs.pixels) = obs.data();
  TrajectoryBatch<float> batch{T,      B, lengths.data(), step_obs, actions.data(), tokens.data(),
                               kTokens};
  Policy::Cache cache;
  Workspace<float> ws;
  std::vector<float> logits(size_t(T) * B * kNumActions);
  const auto dl = RandomFloats(logits.size(), 7, -0.01f, 0.01f);
  std::vector<float> grads(policy.params().size());
  AdamW opt(AdamWOptionsFrom(config, 3e-4, 10000), policy.params());
  policy.Forward(th, batch, &cache, logits.data());  // warm-up, untimed
  policy.Backward(th, &ws, batch, cache, dl.data(), grads);
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    std::fill(grads.begin(), grads.end(), 0.f);
    policy.Forward(th, batch, &cache, logits.data());
    policy.Backward(th, &ws, batch, cache, dl.data(), grads);
    opt.Step(th, &policy.params(), grads);
    benchmark::DoNotOptimize(grads.data());
  }
  ReportCpuRate(state, ProcessCpuSeconds() - cpu0, double(state.iterations()) * T * B);
  state.SetItemsProcessed(state.iterations() * T * B);
  // Backward costs about twice the forward products (the frozen encoder
  // runs neither: its share is left out).
  const double per_step =
      frozen ? double(policy.ForwardFlopsPerStep(kTokens) - policy.EncoderFlopsPerFrame())
             : double(policy.ForwardFlopsPerStep(kTokens));
  ReportFlops(state, 3.0 * per_step * T * B);
}

void BM_Train(benchmark::State& state) { TrainBench(state, false); }
void BM_TrainFrozen(benchmark::State& state) { TrainBench(state, true); }

// Conv layer l of the default CNN.
ConvShape DefaultConvLayer(int layer) {
  const ModelConfig config;
  ConvShape s;
  s.in_c = 3;
  s.in_h = config.image_height;
  s.in_w = config.image_width;
  for (int l = 0; l <= layer; ++l) {
    s.out_c = config.conv_channels[l];
    s.kernel = config.conv_kernel;
    s.stride = config.conv_stride;
    s.pad = config.conv_kernel / 2;
    if (l == layer) break;
    ConvShape next;
    next.in_c = s.out_c, next.in_h = s.out_h(), next.in_w = s.out_w();
    s = next;
  }
  return s;
}

// Each conv layer of the default CNN, forward over 64 frames, one thread;
// BM_ConvLayerIm2Col is the im2col + Gemm path on the same layers (the
// reference the direct convolution is compared with in the same run).
template <bool kIm2Col>
void ConvLayerBench(benchmark::State& state) {
  const ConvShape s = DefaultConvLayer(static_cast<int>(state.range(0)));
  const int N = 64;
  auto x = RandomFloats(N * s.in_size(), 8), w = RandomFloats(s.weight_size(), 9, -0.1f, 0.1f);
  auto b = RandomFloats(s.out_c, 10);
  std::vector<float> y(N * s.out_size());
  Workspace<float> ws;
  for (auto _ : state) {
    (kIm2Col ? Conv2dForwardIm2Col<float> : Conv2dForward<float>)(SerialThreads(), &ws, s, N,
                                                                  w.data(), b.data(), x.data(),
                                                                  y.data(), true);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * N);
  ReportFlops(state, 2.0 * double(s.macs()) * N);
}
void BM_ConvLayer(benchmark::State& state) { ConvLayerBench<false>(state); }
void BM_ConvLayerIm2Col(benchmark::State& state) { ConvLayerBench<true>(state); }

// Each conv layer's backward pass over 64 frames, one thread: weight and bias
// gradients, and the input gradient except at layer 0 (as in training).
void BM_ConvLayerBackward(benchmark::State& state) {
  const int layer = static_cast<int>(state.range(0));
  const ConvShape s = DefaultConvLayer(layer);
  const int N = 64;
  auto x = RandomFloats(N * s.in_size(), 8), w = RandomFloats(s.weight_size(), 9, -0.1f, 0.1f);
  // Without the ReLU mask dy is only read, so the loop times the layer alone.
  auto dy = RandomFloats(N * s.out_size(), 10);
  std::vector<float> dx(layer > 0 ? x.size() : 0), dw(w.size()), db(s.out_c);
  Workspace<float> ws;
  for (auto _ : state) {
    Conv2dBackward<float>(SerialThreads(), &ws, s, N, w.data(), x.data(), nullptr, dy.data(),
                          layer > 0 ? dx.data() : nullptr, dw.data(), db.data(), false);
    benchmark::DoNotOptimize(dw.data());
  }
  state.SetItemsProcessed(state.iterations() * N);
  ReportFlops(state, (layer > 0 ? 4.0 : 2.0) * double(s.macs()) * N);
}

// The linear maps of the step GRU and head at training shapes (rows = T*B =
// 400), forward and weight gradient, one thread.
void BM_LinearLayer(benchmark::State& state) {
  const int M = 400, in = static_cast<int>(state.range(0)), out = static_cast<int>(state.range(1));
  auto x = RandomFloats(size_t(M) * in, 11), w = RandomFloats(size_t(out) * in, 12);
  auto dy = RandomFloats(size_t(M) * out, 13);
  std::vector<float> y(size_t(M) * out), dw(size_t(out) * in);
  LinearParams<float> p{in, out, w.data(), nullptr};
  LinearGrads<float> g{dw.data(), nullptr};
  for (auto _ : state) {
    LinearForward<float>(nullptr, p, M, x.data(), y.data());
    LinearBackwardParams<float>(nullptr, p, g, M, x.data(), dy.data());
    benchmark::DoNotOptimize(dw.data());
  }
  ReportFlops(state, 4.0 * M * in * out);
}

// Eigen and OpenBLAS, one serial product each (GemmOn), on the policy's
// products: what set Gemm's choice of library by shape (gemm.cc).
struct GemmCase {
  const char* what;
  bool ta, tb;
  int M, N, K;
};
constexpr GemmCase kGemmCases[] = {
    {"state_gru.ih_step_B32", false, true, 32, 768, 288},
    {"state_gru.hh_step_B32", false, true, 32, 768, 256},
    {"attn_q_step_B32", false, true, 32, 128, 256},
    {"head.fc1_step_B32", false, true, 32, 256, 384},
    {"head.fc2_step_B32", false, true, 32, 4, 256},
    {"state_gru.ih_step_B8", false, true, 8, 768, 288},
    {"state_gru.ih_step_B12", false, true, 12, 768, 288},
    {"instr_gru.ih_token", false, true, 1, 192, 64},
    {"lora_A_rank8_B32", false, true, 32, 8, 288},
    {"lora_B_rank8_B32", false, true, 32, 768, 8},
    {"state_gru.ih_dW_T50B32", true, false, 768, 288, 1600},
    {"state_gru.hh_dh_step_B32", false, false, 32, 256, 768},
    {"head.fc1_dx_T50B32", false, false, 1600, 384, 256},
    {"square_512", false, false, 512, 512, 512},
};

void BM_GemmLibrary(benchmark::State& state) {
  const auto lib = static_cast<GemmLibrary>(state.range(0));
  const GemmCase& c = kGemmCases[state.range(1)];
  state.SetLabel(std::string(lib == GemmLibrary::kEigen ? "eigen " : "openblas ") + c.what);
  auto a = RandomFloats(size_t(c.M) * c.K, 1), b = RandomFloats(size_t(c.K) * c.N, 2);
  std::vector<float> y(size_t(c.M) * c.N);
  const int lda = c.ta ? c.M : c.K, ldb = c.tb ? c.K : c.N;
  for (auto _ : state) {
    GemmOn<float>(lib, c.ta, c.tb, c.M, c.N, c.K, a.data(), lda, b.data(), ldb, y.data(), c.N,
                  false);
    benchmark::DoNotOptimize(y.data());
  }
  ReportFlops(state, 2.0 * c.M * c.N * c.K);
}

BENCHMARK(BM_GemmPeak)->Arg(256)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GemmLibrary)
    ->ArgsProduct({{static_cast<int>(GemmLibrary::kEigen),
                    static_cast<int>(GemmLibrary::kOpenBlas)},
                   benchmark::CreateDenseRange(0, std::size(kGemmCases) - 1, 1)})
    ->ArgNames({"library", "case"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ConvLayer)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ConvLayerIm2Col)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ConvLayerBackward)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LinearLayer)
    ->Args({288, 768})  // state_gru.ih (F + Ea -> 3S)
    ->Args({256, 768})  // state_gru.hh
    ->Args({384, 256})  // head.fc1
    ->Args({512, 256})  // visual.fc
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Inference)
    ->ArgsProduct({{1, 8, 32}, {1, 2}})
    ->ArgNames({"B", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_Train)
    ->ArgsProduct({{8, 32}, {1, 2}})
    ->ArgNames({"B", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_TrainFrozen)
    ->ArgsProduct({{8, 32}, {1, 2}})
    ->ArgNames({"B", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace budvln::model

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  using budvln::model::g_peak_gflops;
  g_peak_gflops = budvln::model::MeasurePeakGflops();
  std::fprintf(
      stderr,
      "budvln model bench: ISA (Eigen SIMD) = %s; BLAS = %s; sgemm 512^3 peak, 1 thread = %.1f "
      "GFLOP/s\n",
      budvln::model::SimdInstructionSets(), budvln::model::BlasConfig().c_str(), g_peak_gflops);
  benchmark::AddCustomContext("eigen_simd", budvln::model::SimdInstructionSets());
  benchmark::AddCustomContext("blas", budvln::model::BlasConfig());
  benchmark::AddCustomContext("sgemm_peak_gflops_1thread", std::to_string(g_peak_gflops));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
