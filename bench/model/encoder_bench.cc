// The pretrained encoder (model/onnx_encoder.h): frames/s of OpenCV's DNN
// running an ONNX ResNet on batches of B = 8 rendered-size RGB frames, on 1
// and 2 threads, preprocessing included (what an actor pays per block).
// The networks come from scripts/export_encoder.py; the folder holding
// resnet18_112.onnx and resnet18_224.onnx is BUDVLN_BENCH_ENCODERS. The peer
// (PyTorch running the same network, alternated with this) and the command:
// bench/peers/run_encoder_peer.sh.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/log.h"
#include "core/rng.h"
#include "model/onnx_encoder.h"

namespace budvln::model {
namespace {

constexpr int kBatch = 8;

void BM_OnnxEncoder(benchmark::State& state) {
  InitLogging("warn");  // the encoder's load line would land in the JSON on stdout
  const int size = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const char* dir = std::getenv("BUDVLN_BENCH_ENCODERS");
  const std::string file =
      std::string(dir ? dir : "") + "/resnet18_" + std::to_string(size) + ".onnx";
  if (dir == nullptr || !std::filesystem::exists(file)) {
    state.SkipWithError("set BUDVLN_BENCH_ENCODERS (bench/peers/run_encoder_peer.sh makes it)");
    return;
  }
  EncoderSpec spec;
  spec.onnx = file;
  spec.height = spec.width = size;
  const OnnxEncoder encoder(spec, size, size);
  const Threads pool(threads);
  Rng rng(5);
  std::vector<uint8_t> frames(size_t(kBatch) * size * size * 3);
  for (uint8_t& p : frames) p = static_cast<uint8_t>(rng.UniformInt(256));
  std::vector<float> features(size_t(kBatch) * encoder.dim());
  encoder.Encode(pool, kBatch, frames.data(), features.data());  // warm-up: buffers
  for (auto _ : state) {
    encoder.Encode(pool, kBatch, frames.data(), features.data());
    benchmark::DoNotOptimize(features.data());
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_OnnxEncoder)
    ->ArgNames({"size", "threads"})
    ->Args({112, 1})
    ->Args({112, 2})
    ->Args({224, 1})
    ->Args({224, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace budvln::model
