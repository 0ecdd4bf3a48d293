// Frames per second of both backends on the 10-room demo house, per core
// (one thread) and with 2 threads, at 64x64, 128x128 and 224x224; and, in
// the same run, the raw Embree ray-cast rate of the same primary rays with no
// shading and no output (EmbreeRenderer::TraceOnly), the physical limit of
// the ray caster. Each thread owns its renderer; all share one RenderScene.
// Poses cycle through a fixed list (two per room), so runs are repeatable.
// BM_TexturedVsPlain: a scan-sized textured house against its flat twin;
// BM_LoadTexturedScene: loading it from its .glb and from its scene pack.
#include <benchmark/benchmark.h>
#include <time.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "env/render/demo_house.h"
#include "env/render/embree_renderer.h"
#include "env/render/renderer.h"
#include "env/render/texture_bake.h"
#include "env/scene_io.h"
#include "env/scene_pack.h"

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

double WallSeconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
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

// A house of scan size, textured (docs/real-data.md): the demo house grown
// to 40 x 42 rooms (about a million triangles), its patterns baked into
// images (texture_bake.h) at 400 texels/m (about 100 MB of them), and the same house with those
// images dropped (flat colours, same geometry and uvs).
struct LargeFixture {
  std::shared_ptr<const RenderScene> textured, plain;
  std::vector<Pose> poses;
  double texture_mb = 0;
};

const LargeFixture& Large() {
  static const LargeFixture* fixture = [] {
    auto* f = new LargeFixture;
    DemoHouseSpec spec;
    spec.rows = 40;
    spec.cols = 42;
    BakeOptions bake;
    bake.texels_per_m = 400;
    auto textured = std::make_shared<const Scene>(BakeTextures(DemoHouse(spec), bake));
    Scene plain = *textured;
    plain.images.clear();
    for (Material& m : plain.materials) m.image = -1;
    for (const TextureImage& image : textured->images) {
      for (const MipLevel& l : image.levels)
        f->texture_mb += static_cast<double>(l.rgb.size()) / 1e6;
    }
    float yaw = 0.f;
    for (size_t r = 0; r < textured->rooms.size() && f->poses.size() < 40; r += 37) {
      const auto& p = textured->rooms[r].floor_polygon;
      f->poses.push_back({{(p[0][0] + p[2][0]) / 2, 0.f, (p[0][1] + p[2][1]) / 2}, yaw});
      yaw += kYawStep;
    }
    f->textured = SharedRenderScene(textured);
    f->plain = SharedRenderScene(std::make_shared<const Scene>(std::move(plain)));
    return f;
  }();
  return *fixture;
}

// Textured and flat frames of the large house from the same poses, by the
// backend range(1) names (0 Embree, 1 OSMesa), alternating frame by frame
// as BM_EmbreeShadedVsRaw does.
void BM_TexturedVsPlain(benchmark::State& state) {
  const LargeFixture& f = Large();
  const int size = static_cast<int>(state.range(0));
  const char* backend = state.range(1) == 0 ? kBackendEmbree : kBackendOsmesa;
  auto textured = MakeRenderer(Config(backend, size), f.textured);
  auto plain = MakeRenderer(Config(backend, size), f.plain);
  std::vector<uint8_t> rgb(textured->rgb_size());
  // Mesa rasterizes on threads of its own: its frames are timed by the wall
  // clock (run on a quiet machine), Embree's by this thread's CPU clock.
  const auto clock = state.range(1) == 0 ? ThreadCpuSeconds : WallSeconds;
  size_t i = 0;
  double t_textured = 0, t_plain = 0;
  for (auto _ : state) {
    const Pose& pose = f.poses[i++ % f.poses.size()];
    const double t0 = clock();
    textured->Render(pose, rgb, {});
    const double t1 = clock();
    plain->Render(pose, rgb, {});
    const double t2 = clock();
    t_textured += t1 - t0;
    t_plain += t2 - t1;
    benchmark::DoNotOptimize(rgb.data());
  }
  const auto n = static_cast<double>(state.iterations());
  state.SetLabel(backend);
  state.counters["textured_fps_core"] = n / t_textured;
  state.counters["plain_fps_core"] = n / t_plain;
  state.counters["textured_over_plain"] = t_plain / t_textured;
  state.counters["triangles"] = static_cast<double>(f.textured->triangles().size());
  state.counters["texture_MB"] = f.texture_mb;
}

// Resident memory of this process (bytes), from /proc/self/statm.
double ResidentBytes() {
  int64_t pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%" SCNd64 " %" SCNd64, &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// The large textured house as a foreign .glb (written by SaveScene, its
// sidecar removed: images embedded as PNG) in a temporary folder, and the
// bytes the loaded scene holds (geometry, uvs, images with their levels).
struct LargeFile {
  std::string path;
  double decoded_bytes = 0;
};

const LargeFile& LargeGlb() {
  static const LargeFile* file = [] {
    auto* f = new LargeFile;
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("budvln_bench_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    f->path = (dir / "large.glb").string();
    {
      DemoHouseSpec spec;
      spec.rows = 40;
      spec.cols = 42;
      BakeOptions bake;
      bake.texels_per_m = 400;
      const Scene scene = BakeTextures(DemoHouse(spec), bake);
      SaveScene(scene, f->path);
      f->decoded_bytes = static_cast<double>(scene.vertices.size() * sizeof(Vec3f) +
                                             scene.uvs.size() * sizeof(scene.uvs[0]) +
                                             scene.triangles.size() * (12 + 2 + 4));
      for (const TextureImage& image : scene.images) {
        for (const MipLevel& l : image.levels)
          f->decoded_bytes += static_cast<double>(l.rgb.size());
      }
    }
    std::filesystem::remove(SemanticPathFor(f->path));
    std::atexit(
        [] { std::filesystem::remove_all(std::filesystem::path(LargeGlb().path).parent_path()); });
    return f;
  }();
  return *file;
}

// Loading the large textured house: range(0) 0 cold (parse the glTF,
// decode the PNGs, make the mip levels, write the pack), 1 from its pack
// (scene_pack.h). Resident memory is measured around the first load of
// the process (run this benchmark alone for that figure).
void BM_LoadTexturedScene(benchmark::State& state) {
  const LargeFile& f = LargeGlb();
  const bool from_pack = state.range(0) == 1;
  const std::string pack = ScenePackPathFor(f.path);
  if (from_pack) LoadScene(f.path);  // makes the pack
  double rss_growth = -1;
  for (auto _ : state) {
    if (!from_pack) {
      state.PauseTiming();
      std::filesystem::remove(pack);
      state.ResumeTiming();
    }
    const double before = ResidentBytes();
    Scene scene = LoadScene(f.path);
    if (rss_growth < 0) rss_growth = ResidentBytes() - before;
    benchmark::DoNotOptimize(scene.vertices.data());
  }
  state.counters["decoded_MB"] = f.decoded_bytes / 1e6;
  state.counters["rss_growth_MB"] = rss_growth / 1e6;
  state.counters["rss_over_decoded"] = rss_growth / f.decoded_bytes;
  state.counters["glb_MB"] = static_cast<double>(std::filesystem::file_size(f.path)) / 1e6;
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
BENCHMARK(BM_LoadTexturedScene)->Arg(0)->Arg(1)->Iterations(3)->Unit(benchmark::kSecond);
BENCHMARK(BM_TexturedVsPlain)->ArgsProduct({{64, 224}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace budvln::env

BENCHMARK_MAIN();
