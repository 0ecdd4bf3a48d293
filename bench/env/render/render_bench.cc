// Frames per second of both backends on the 10-room demo house, per core
// (one thread) and with 2 threads, at 64x64, 128x128 and 224x224; and, in
// the same run, the raw Embree ray-cast rate of the same primary rays with no
// shading and no output (EmbreeRenderer::TraceOnly), the physical limit of
// the ray caster. Each thread owns its renderer; all share one RenderScene.
// Poses cycle through a fixed list (two per room), so runs are repeatable.
#include <benchmark/benchmark.h>
#include <time.h>

#include <memory>
#include <vector>

#include "env/render/demo_house.h"
#include "env/render/embree_renderer.h"
#include "env/render/renderer.h"

namespace budvln::env {
namespace {

constexpr int kPosesPerRoom = 2;
constexpr float kYawStep = 0.7f;  // radians between successive poses

struct Fixture {
  std::shared_ptr<const RenderScene> scene;
  std::vector<Pose> poses;
};

const Fixture& Shared() {
  static const Fixture* fixture = [] {
    auto* f = new Fixture;
    auto scene = std::make_shared<const Scene>(DemoHouse({}));
    f->scene = SharedRenderScene(scene);
    float yaw = 0.f;
    for (const Room& room : scene->rooms) {
      const auto& p = room.floor_polygon;
      const float cx = (p[0][0] + p[2][0]) / 2;
      const float cz = (p[0][1] + p[2][1]) / 2;
      for (int k = 0; k < kPosesPerRoom; ++k) {
        f->poses.push_back({{cx, room.floor_y, cz}, yaw});
        yaw += kYawStep;
      }
    }
    return f;
  }();
  return *fixture;
}

RenderConfig Config(const char* backend, int size) {
  RenderConfig c;
  c.backend = backend;
  c.width = size;
  c.height = size;
  return c;
}

void SetCounters(benchmark::State& state, int size, int64_t frames) {
  state.SetItemsProcessed(frames);
  state.counters["Mrays/s"] = benchmark::Counter(static_cast<double>(frames) * size * size / 1e6,
                                                 benchmark::Counter::kIsRate);
}

void BM_EmbreeRaw(benchmark::State& state) {
  const Fixture& f = Shared();
  const int size = static_cast<int>(state.range(0));
  EmbreeRenderer renderer(Config(kBackendEmbree, size), f.scene);
  size_t i = 0;
  int64_t hits = 0;
  for (auto _ : state) {
    hits += renderer.TraceOnly(f.poses[i++ % f.poses.size()]);
  }
  benchmark::DoNotOptimize(hits);
  SetCounters(state, size, state.iterations());
  state.counters["hit_share"] =
      static_cast<double>(hits) / (static_cast<double>(state.iterations()) * size * size);
}

void Shaded(benchmark::State& state, const char* backend) {
  const Fixture& f = Shared();
  const int size = static_cast<int>(state.range(0));
  auto renderer = MakeRenderer(Config(backend, size), f.scene);
  std::vector<uint8_t> rgb(renderer->rgb_size());
  size_t i = 0;
  for (auto _ : state) {
    renderer->Render(f.poses[i++ % f.poses.size()], rgb, {});
    benchmark::DoNotOptimize(rgb.data());
  }
  SetCounters(state, size, state.iterations());
}

void BM_EmbreeShaded(benchmark::State& state) { Shaded(state, kBackendEmbree); }
void BM_Osmesa(benchmark::State& state) { Shaded(state, kBackendOsmesa); }

void BM_EmbreeShadedWithDepth(benchmark::State& state) {
  const Fixture& f = Shared();
  const int size = static_cast<int>(state.range(0));
  auto renderer = MakeRenderer(Config(kBackendEmbree, size), f.scene);
  std::vector<uint8_t> rgb(renderer->rgb_size());
  std::vector<float> depth(renderer->depth_size());
  size_t i = 0;
  for (auto _ : state) {
    renderer->Render(f.poses[i++ % f.poses.size()], rgb, depth);
    benchmark::DoNotOptimize(rgb.data());
  }
  SetCounters(state, size, state.iterations());
}

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Raw ray casting and shaded frames of the same poses, alternating frame by
// frame and timed by this thread's CPU clock: the ratio is robust against
// other load on the machine, which slows both halves alike.
void BM_EmbreeShadedVsRaw(benchmark::State& state) {
  const Fixture& f = Shared();
  const int size = static_cast<int>(state.range(0));
  EmbreeRenderer renderer(Config(kBackendEmbree, size), f.scene);
  std::vector<uint8_t> rgb(renderer.rgb_size());
  size_t i = 0;
  int64_t hits = 0;
  double raw = 0, shaded = 0;
  for (auto _ : state) {
    const Pose& pose = f.poses[i++ % f.poses.size()];
    const double t0 = ThreadCpuSeconds();
    hits += renderer.TraceOnly(pose);
    const double t1 = ThreadCpuSeconds();
    renderer.Render(pose, rgb, {});
    const double t2 = ThreadCpuSeconds();
    raw += t1 - t0;
    shaded += t2 - t1;
    benchmark::DoNotOptimize(rgb.data());
  }
  benchmark::DoNotOptimize(hits);
  const auto n = static_cast<double>(state.iterations());
  // Per thread (averaged over threads): with T threads on T free cores the
  // total rate is T times these.
  const auto avg = benchmark::Counter::kAvgThreads;
  state.counters["raw_fps_core"] = benchmark::Counter(n / raw, avg);
  state.counters["shaded_fps_core"] = benchmark::Counter(n / shaded, avg);
  state.counters["shaded_over_raw"] = benchmark::Counter(raw / shaded, avg);
  state.counters["raw_Mrays_core"] = benchmark::Counter(n * size * size / raw / 1e6, avg);
  state.counters["triangles"] =
      benchmark::Counter(static_cast<double>(f.scene->triangles().size()), avg);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (int size : {64, 128, 224}) b->Arg(size);
  b->Threads(1)->Threads(2)->UseRealTime()->MeasureProcessCPUTime();
}

BENCHMARK(BM_EmbreeShadedVsRaw)->Arg(64)->Arg(128)->Arg(224)->Threads(1)->Threads(2);
BENCHMARK(BM_EmbreeRaw)->Apply(Sizes);
BENCHMARK(BM_EmbreeShaded)->Apply(Sizes);
BENCHMARK(BM_EmbreeShadedWithDepth)->Arg(64)->UseRealTime();
BENCHMARK(BM_Osmesa)->Apply(Sizes);

}  // namespace
}  // namespace budvln::env

BENCHMARK_MAIN();
