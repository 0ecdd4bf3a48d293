#include "render_testing.h"

#include <cmath>
#include <cstdlib>

#include "env/scene_builder.h"

// Mesa keeps the framebuffer it makes for each OSMesaMakeCurrent until the
// process ends (after OSMesaDestroyContext too); LeakSanitizer reports it.
// Suppressed for libOSMesa only, so leaks of our own code still fail tests.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }

namespace budvln::env::render_testing {

Scene WallAhead(float distance, float height, float half_width) {
  SceneBuilder b("test/wall_ahead");
  const uint16_t m = b.AddMaterial("wall", {200, 100, 50}, Texture::kPlain);
  // Counter-clockwise seen from +Z (its front faces the agent).
  b.AddQuad({-half_width, 0.f, -distance}, {half_width, 0.f, -distance},
            {half_width, height, -distance}, {-half_width, height, -distance}, m);
  return b.Build();
}

Scene Pole(float x, float z, float side, float height) {
  SceneBuilder b("test/pole");
  const uint16_t m = b.AddMaterial("pole", {30, 200, 30}, Texture::kPlain);
  const float h = side / 2;
  b.AddBox({{x - h, 0.f, z - h}, {x + h, height, z + h}}, m);
  return b.Build();
}

Scene GoldenRoom() {
  SceneBuilder b("test/golden_room");
  RoomSpec room;
  room.type = "living_room";
  room.x0 = 0;
  room.z0 = 0;
  room.x1 = 5;
  room.z1 = 6;
  room.floor_material = b.AddMaterial("floor", {165, 120, 80}, Texture::kPlanks);
  room.wall_material = b.AddMaterial("wall", {170, 200, 225}, Texture::kPaint);
  room.ceiling = true;
  room.ceiling_material = b.AddMaterial("ceiling", {240, 240, 235}, Texture::kPaint);
  room.doors.push_back({Side::kNorth, 3.5f, 0.9f, kDefaultDoorHeight, -1});
  const int32_t r = b.AddRoom(room);
  b.AddObject("rug_box", "wine", {{0.8f, 0.f, 1.0f}, {1.8f, 0.4f, 2.0f}},
              b.AddMaterial("carpet", {120, 60, 60}, Texture::kCarpet), r);
  b.AddObject("tile_box", "grey", {{3.0f, 0.f, 0.6f}, {4.2f, 0.9f, 1.4f}},
              b.AddMaterial("tiles", {200, 200, 195}, Texture::kTiles), r);
  b.AddObject("cabinet", "red", {{4.3f, 0.f, 2.5f}, {4.8f, 1.8f, 3.5f}},
              b.AddMaterial("red", {180, 40, 40}, Texture::kPlain), r);
  return b.Build();
}

std::shared_ptr<const RenderScene> Share(Scene scene) {
  return SharedRenderScene(std::make_shared<const Scene>(std::move(scene)));
}

RenderConfig Config(const std::string& backend, int width, int height, double hfov_deg) {
  RenderConfig c;
  c.backend = backend;
  c.width = width;
  c.height = height;
  c.hfov_deg = hfov_deg;
  return c;
}

Frame RenderOne(Renderer* renderer, const Pose& pose) {
  Frame f;
  f.rgb.resize(renderer->rgb_size());
  f.depth.resize(renderer->depth_size());
  renderer->Render(pose, f.rgb, f.depth);
  return f;
}

double MeanAbsDiff(std::span<const uint8_t> a, std::span<const uint8_t> b) {
  if (a.size() != b.size() || a.empty()) return 1e9;
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int{a[i]} - int{b[i]});
  return sum / static_cast<double>(a.size());
}

}  // namespace budvln::env::render_testing
