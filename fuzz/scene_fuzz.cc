// Scene files (env/scene_io.h): arbitrary bytes as a .glb (tinygltf and our
// reader of it, node tree included), arbitrary text as the semantic sidecar
// of a valid scene, and as the habitat stage config beside a valid foreign
// .glb (env/scene_frame.h), and arbitrary bytes as a scene pack
// (env/scene_pack.h; the key it is checked against is the one it holds, so
// inputs get past that check). The first byte picks which. Either an Error
// or a scene.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>

#include "core/error.h"
#include "env/sample_scenes.h"
#include "env/scene_frame.h"
#include "env/scene_io.h"
#include "env/scene_pack.h"
#include "fuzz_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const std::string glb = budvln::fuzz::ScratchPath("scene.glb");
  try {
    if (data[0] % 4 == 3) {
      const std::span<const uint8_t> pack(data + 1, size - 1);
      uint64_t key = 0;
      if (pack.size() >= 16) std::memcpy(&key, pack.data() + 8, sizeof(key));
      budvln::env::DecodeScenePack(pack, key, "fuzz.scenepack");
    } else if (data[0] % 4 == 0) {
      budvln::fuzz::WriteScratch(glb, data + 1, size - 1);
      budvln::env::LoadScene(glb);
    } else if (data[0] % 4 == 2) {
      // A foreign .glb (ours without its sidecar), written once, and the
      // fuzzed text as its <stem>.stage_config.json.
      static const std::string stage = [] {
        const std::string path = budvln::fuzz::ScratchPath("stage.glb");
        budvln::env::SaveScene(budvln::env::TwoRooms(4.f, 1.f), path);
        std::remove(budvln::env::SemanticPathFor(path).c_str());
        return path;
      }();
      static const std::string config = budvln::fuzz::ScratchPath("stage.stage_config.json");
      budvln::fuzz::WriteScratch(config, data + 1, size - 1);
      budvln::env::LoadScene(stage, budvln::env::SceneFrame::kHabitat);
    } else {
      static const budvln::env::Scene base = budvln::env::TwoRooms(4.f, 1.f);
      budvln::env::Scene scene = base;
      budvln::env::ApplySemanticsJson(
          std::string(reinterpret_cast<const char*>(data) + 1, size - 1), "fuzz.semantic.json",
          &scene);
    }
  } catch (const budvln::Error& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) std::abort();
  }
  return 0;
}
