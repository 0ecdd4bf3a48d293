// Scene files (env/scene_io.h): arbitrary bytes as a .glb (tinygltf and our
// reader of it), and arbitrary text as the semantic sidecar of a valid scene.
// The first byte picks which. Either an Error or a scene.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "env/sample_scenes.h"
#include "env/scene_io.h"
#include "fuzz_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const std::string glb = budvln::fuzz::ScratchPath("scene.glb");
  try {
    if (data[0] % 2 == 0) {
      budvln::fuzz::WriteScratch(glb, data + 1, size - 1);
      budvln::env::LoadScene(glb);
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
