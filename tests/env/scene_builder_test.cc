#include "env/scene_builder.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace budvln::env {
namespace {

Vec3f Normal(const Scene& s, size_t t) {
  const auto& tri = s.triangles[t];
  const Vec3f& a = s.vertices[tri[0]];
  const Vec3f& b = s.vertices[tri[1]];
  const Vec3f& c = s.vertices[tri[2]];
  const Vec3f e1{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const Vec3f e2{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  return {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
          e1[0] * e2[1] - e1[1] * e2[0]};
}

Vec3f Centroid(const Scene& s, size_t t) {
  Vec3f c{};
  for (uint32_t i : s.triangles[t]) {
    for (int k = 0; k < 3; ++k) c[k] += s.vertices[i][k] / 3;
  }
  return c;
}

TEST(SceneBuilder, BoxFacesPointOutward) {
  SceneBuilder b("box");
  const uint16_t m = b.AddMaterial("grey", {128, 128, 128});
  b.AddBox({{1, 0, 2}, {3, 1, 5}}, m);
  const Scene s = b.Build();
  ASSERT_EQ(s.triangles.size(), 12u);
  const Vec3f center{2, 0.5f, 3.5f};
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const Vec3f n = Normal(s, t);
    const Vec3f c = Centroid(s, t);
    const float out =
        n[0] * (c[0] - center[0]) + n[1] * (c[1] - center[1]) + n[2] * (c[2] - center[2]);
    EXPECT_GT(out, 0) << "triangle " << t;
  }
  EXPECT_EQ(s.bounds.min, (Vec3f{1, 0, 2}));
  EXPECT_EQ(s.bounds.max, (Vec3f{3, 1, 5}));
}

TEST(SceneBuilder, FloorFacesUpCeilingDown) {
  SceneBuilder b("quads");
  const uint16_t m = b.AddMaterial("floor", {200, 180, 150}, Texture::kPlanks);
  b.AddFloor(0, 0, 2, 3, 0, m);
  b.AddCeiling(0, 0, 2, 3, 2.7f, m);
  const Scene s = b.Build();
  ASSERT_EQ(s.triangles.size(), 4u);
  EXPECT_GT(Normal(s, 0)[1], 0);
  EXPECT_GT(Normal(s, 1)[1], 0);
  EXPECT_LT(Normal(s, 2)[1], 0);
  EXPECT_LT(Normal(s, 3)[1], 0);
}

TEST(SceneBuilder, MaterialsAreDeduplicatedByName) {
  SceneBuilder b("m");
  EXPECT_EQ(b.AddMaterial("a", {1, 2, 3}), 0);
  EXPECT_EQ(b.AddMaterial("b", {1, 2, 3}), 1);
  EXPECT_EQ(b.AddMaterial("a", {9, 9, 9}), 0);
  EXPECT_THROW(b.AddBox({{0, 0, 0}, {1, 1, 1}}, 7), Error);
}

TEST(SceneBuilder, RoomWithDoorRecordsPolygonAndDoor) {
  SceneBuilder b("room");
  const uint16_t f = b.AddMaterial("floor", {100, 100, 100});
  const uint16_t w = b.AddMaterial("wall", {230, 230, 230}, Texture::kPaint);
  RoomSpec spec;
  spec.type = "kitchen";
  spec.x0 = 0;
  spec.z0 = 0;
  spec.x1 = 4;
  spec.z1 = 3;
  spec.floor_material = f;
  spec.wall_material = w;
  spec.doors.push_back(DoorSpec{Side::kEast, 1.5f, 1.0f, kDefaultDoorHeight, -1});
  EXPECT_EQ(b.AddRoom(spec), 0);
  const Scene s = b.Build();
  ASSERT_EQ(s.rooms.size(), 1u);
  const Room& r = s.rooms[0];
  EXPECT_EQ(r.type, "kitchen");
  ASSERT_EQ(r.floor_polygon.size(), 4u);
  // Counter-clockwise seen from above (+Y) means a negative shoelace sum in (x, z).
  double area = 0;
  for (size_t i = 0; i < 4; ++i) {
    const auto& p = r.floor_polygon[i];
    const auto& q = r.floor_polygon[(i + 1) % 4];
    area += p[0] * q[1] - q[0] * p[1];
  }
  EXPECT_NEAR(std::abs(area) / 2, 12.0, 1e-6);
  ASSERT_EQ(r.doors.size(), 1u);
  EXPECT_EQ(r.doors[0].center, (Vec3f{4, 0, 1.5f}));
  // Floor (2) + north, south, west walls (12 each) + east wall in two pieces
  // plus a lintel (36).
  EXPECT_EQ(s.triangles.size(), 2u + 3 * 12 + 3 * 12);
  // No wall geometry inside the door opening below the door height.
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const Vec3f c = Centroid(s, t);
    const bool in_opening = std::abs(c[0] - 4) < 0.05f && std::abs(c[2] - 1.5f) < 0.45f &&
                            c[1] < kDefaultDoorHeight - 0.01f;
    EXPECT_FALSE(in_opening) << "triangle " << t;
  }
}

TEST(SceneBuilder, RejectsBadDoorsAndBoxes) {
  SceneBuilder b("bad");
  const uint16_t m = b.AddMaterial("m", {1, 1, 1});
  EXPECT_THROW(b.AddBox({{0, 0, 0}, {0, 1, 1}}, m), Error);
  EXPECT_THROW(b.AddWall({0, 0}, {2, 0}, 0, 2.7f, 0.1f, m, {{1.9f, 0.5f}}), Error);
  EXPECT_THROW(b.AddWall({0, 0}, {2, 0}, 0, 2.7f, 0.1f, m, {{0.8f, 0.5f}, {1.1f, 0.5f}}), Error);
  EXPECT_THROW(b.AddWall({0, 0}, {2, 1}, 0, 2.7f, 0.1f, m), Error);
  EXPECT_EQ(b.AddObject("sofa", "red", {{0, 0, 0}, {1, 0.5f, 1}}, m, -1), 0);
  EXPECT_EQ(b.AddObject("plant", "green", {{2, 0, 0}, {2.3f, 1, 0.3f}}, m, -1), 1);
  const Scene s = b.Build();
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.triangle_object.front(), 0);
  EXPECT_EQ(s.triangle_object.back(), 1);
}

}  // namespace
}  // namespace budvln::env
