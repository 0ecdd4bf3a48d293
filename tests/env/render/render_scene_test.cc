// RenderScene (validation, rooms and lights, the shared cache), config
// validation, and the shading's visible effects.
#include <gtest/gtest.h>
#include <xmmintrin.h>

#include "core/error.h"
#include "env/render/demo_house.h"
#include "env/scene_builder.h"
#include "render_testing.h"

namespace budvln::env {
namespace {

using render_testing::Config;
using render_testing::RenderOne;
using render_testing::Share;

Scene TwoRoomsSharingAWall() {
  SceneBuilder b("test/two_rooms");
  RoomSpec west;
  west.x0 = 0;
  west.z0 = 0;
  west.x1 = 4;
  west.z1 = 4;
  west.floor_material = b.AddMaterial("floor", {150, 150, 150});
  west.wall_material = b.AddMaterial("wall", {200, 200, 200});
  RoomSpec east = west;
  east.x0 = 4;
  east.x1 = 8;
  east.walls[static_cast<int>(Side::kWest)] = false;  // built by the west room
  b.AddRoom(west);
  b.AddRoom(east);
  return b.Build();
}

TEST(RenderSceneTest, EachSideOfASharedWallIsLitByItsOwnRoom) {
  auto rs = Share(TwoRoomsSharingAWall());
  const Scene& s = rs->scene();
  int west_faces = 0, east_faces = 0;
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const ShadeTriangle& st = rs->triangles()[t];
    const Vec3f& v = s.vertices[s.triangles[t][0]];
    if (std::fabs(std::fabs(v[0]) - 4.f) > 0.06f || std::fabs(st.normal[1]) > 0.5f) continue;
    if (v[1] > 1.f) continue;  // the faces of the shared wall's base
    if (st.normal[0] < -0.9f && std::fabs(v[0] - 3.95f) < 1e-3f) {
      EXPECT_EQ(st.room_front, 0) << "west face of the shared wall";
      ++west_faces;
    }
    if (st.normal[0] > 0.9f && std::fabs(v[0] - 4.05f) < 1e-3f) {
      EXPECT_EQ(st.room_front, 1) << "east face of the shared wall";
      ++east_faces;
    }
  }
  EXPECT_GT(west_faces, 0);
  EXPECT_GT(east_faces, 0);
  ASSERT_EQ(rs->light_anchors().size(), 2u);
  EXPECT_FLOAT_EQ(rs->light_anchors()[0][0], 2.f);
  EXPECT_FLOAT_EQ(rs->light_anchors()[1][0], 6.f);
  EXPECT_EQ(RoomContaining(s, {2.f, 1.f, 2.f}), 0);
  EXPECT_EQ(RoomContaining(s, {6.f, 1.f, 2.f}), 1);
  EXPECT_EQ(RoomContaining(s, {9.f, 1.f, 2.f}), -1);
}

TEST(RenderSceneTest, RejectsMalformedScenes) {
  Scene bad_index;
  bad_index.id = "bad";
  bad_index.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  bad_index.triangles = {{0, 1, 3}};
  bad_index.triangle_material = {0};
  bad_index.materials = {Material{}};
  EXPECT_THROW(RenderScene(std::make_shared<const Scene>(bad_index)), Error);
  Scene bad_material = bad_index;
  bad_material.triangles = {{0, 1, 2}};
  bad_material.triangle_material = {4};
  EXPECT_THROW(RenderScene(std::make_shared<const Scene>(bad_material)), Error);
  Scene missing = bad_material;
  missing.triangle_material = {};
  EXPECT_THROW(RenderScene(std::make_shared<const Scene>(missing)), Error);
}

TEST(RenderSceneTest, SharedRenderSceneIsBuiltOncePerScene) {
  auto scene = std::make_shared<const Scene>(render_testing::GoldenRoom());
  auto a = SharedRenderScene(scene);
  auto b = SharedRenderScene(scene);
  EXPECT_EQ(a.get(), b.get());
  auto other = SharedRenderScene(std::make_shared<const Scene>(render_testing::GoldenRoom()));
  EXPECT_NE(a.get(), other.get());
}

TEST(RenderConfigTest, InvalidConfigsAreErrors) {
  auto scene = Share(render_testing::GoldenRoom());
  RenderConfig c = Config(kBackendEmbree, 8, 8);
  c.background_rgb = {1, 2};
  EXPECT_THROW(MakeRenderer(c, scene), Error);
  c = Config("vulkan", 8, 8);
  EXPECT_THROW(MakeRenderer(c, scene), Error);
  c = Config(kBackendEmbree, 0, 8);
  EXPECT_THROW(MakeRenderer(c, scene), Error);
  c = Config(kBackendEmbree, 8, 8);
  c.near_m = 20.0;
  EXPECT_THROW(MakeRenderer(c, scene), Error);
}

class ShadingTest : public ::testing::TestWithParam<const char*> {};

double Mean(const std::vector<uint8_t>& v) {
  double s = 0;
  for (uint8_t x : v) s += x;
  return s / static_cast<double>(v.size());
}

TEST_P(ShadingTest, CeilingLightBrightensAndFalloffDims) {
  auto scene = Share(render_testing::GoldenRoom());
  const Pose pose{{2.5f, 0.f, 5.5f}, 0.f};
  RenderConfig c = Config(GetParam(), 48, 48);
  auto lit = RenderOne(MakeRenderer(c, scene).get(), pose);
  c.light_intensity = 0.0;
  auto ambient = RenderOne(MakeRenderer(c, scene).get(), pose);
  c = Config(GetParam(), 48, 48);
  c.light_falloff = 1.0;
  auto dim = RenderOne(MakeRenderer(c, scene).get(), pose);
  EXPECT_GT(Mean(lit.rgb), Mean(ambient.rgb) + 10.0);
  EXPECT_LT(Mean(dim.rgb), Mean(lit.rgb) - 5.0);
  EXPECT_GT(Mean(dim.rgb), Mean(ambient.rgb));
}

TEST_P(ShadingTest, RenderLeavesTheCallersFloatModeAlone) {
  auto renderer = MakeRenderer(Config(GetParam(), 8, 8), Share(render_testing::GoldenRoom()));
  const unsigned before = _mm_getcsr();
  RenderOne(renderer.get(), Pose{{2.5f, 0.f, 5.f}, 0.f});
  EXPECT_EQ(_mm_getcsr(), before);
}

TEST_P(ShadingTest, TexturesMakeSurfacesVary) {
  // The planks floor under the camera is not one flat colour.
  auto renderer = MakeRenderer(Config(GetParam(), 64, 64), Share(render_testing::GoldenRoom()));
  const auto f = RenderOne(renderer.get(), Pose{{2.5f, 0.f, 5.5f}, 0.f});
  int lo = 255, hi = 0;
  for (int x = 0; x < 64; ++x) {
    const int v = f.rgb[(63 * 64 + x) * 3];  // bottom row: the floor
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GT(hi - lo, 20);
}

INSTANTIATE_TEST_SUITE_P(Backends, ShadingTest, ::testing::ValuesIn(render_testing::kBackends));

TEST(DemoHouseTest, TenRoomsInTheBenchmarkRange) {
  const Scene s = DemoHouse({});
  EXPECT_EQ(s.rooms.size(), 10u);
  EXPECT_GE(s.triangles.size(), 5000u);
  EXPECT_LE(s.triangles.size(), 20000u);
  EXPECT_THROW(DemoHouse({.rows = 0}), Error);
}

}  // namespace
}  // namespace budvln::env
