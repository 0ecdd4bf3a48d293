#include "env/navmesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "env/nav_query.h"
#include "env/sample_scenes.h"
#include "env/scene_builder.h"
#include "testing.h"

namespace budvln::env {
namespace {

// Geodesic distances must match the analytic value within this.
constexpr double kTolerance = 0.02;

std::shared_ptr<const NavMesh> Mesh(const Scene& s) { return NavMesh::Build(s, NavMeshConfig{}); }

TEST(NavMesh, StraightCorridorDistanceIsEuclidean) {
  NavQuery q(Mesh(StraightCorridor(10, 1)));
  EXPECT_EQ(q.mesh().num_islands(), 1);
  const NavPoint a = q.Snap({1, 0, 0.5f});
  const NavPoint b = q.Snap({9, 0, 0.5f});
  ASSERT_TRUE(a.valid() && b.valid());
  EXPECT_NEAR(a.position[0], 1, 1e-4);
  EXPECT_NEAR(b.position[2], 0.5, 1e-4);
  EXPECT_NEAR(q.GeodesicDistance(a, b), 8.0, kTolerance);
  EXPECT_NEAR(q.GeodesicDistance(Vec3f{1, 0, 0.5f}, Vec3f{9, 0, 0.5f}), 8.0, kTolerance);
  std::vector<Vec3f> path;
  ASSERT_TRUE(q.Path(a, b, &path));
  EXPECT_EQ(path.size(), 2u);
}

TEST(NavMesh, CorridorIsErodedByTheAgentRadius) {
  NavQuery q(Mesh(StraightCorridor(10, 1)));
  // A point in the free space but within the agent radius of the wall snaps
  // inward by about the radius (voxel quantisation: one cell).
  const NavPoint p = q.Snap({5, 0, 0.02f});
  ASSERT_TRUE(p.valid());
  EXPECT_NEAR(p.position[2], 0.1, 0.05 + 1e-4);
}

TEST(NavMesh, LCorridorDistanceMatchesAnalyticWithinTwoCentimetres) {
  const float arm = 6, width = 1;
  NavQuery q(Mesh(LCorridor(arm, width)));
  const Vec3f a{1, 0, 0.5f}, b{5.5f, 0, 5};
  const NavPoint pa = q.Snap(a), pb = q.Snap(b);
  // The ideal path bends around the inner corner (arm - width, width) offset
  // by the agent radius r along both axes: A -> (arm - width + r, width - r) -> B.
  const double r = NavMeshConfig{}.agent_radius_m;
  const double cx = arm - width + r, cz = width - r;
  const double analytic = std::hypot(cx - a[0], cz - a[2]) + std::hypot(b[0] - cx, b[2] - cz);
  EXPECT_NEAR(q.GeodesicDistance(pa, pb), analytic, kTolerance);
  // The path turns the corner near the offset point.
  std::vector<Vec3f> path;
  ASSERT_TRUE(q.Path(pa, pb, &path));
  ASSERT_GE(path.size(), 3u);
  EXPECT_NEAR(path[1][0], cx, 0.06);
  EXPECT_NEAR(path[1][2], cz, 0.06);
  // Straight-line distance would cut through the wall: the geodesic is longer.
  EXPECT_GT(q.GeodesicDistance(pa, pb), std::hypot(b[0] - a[0], b[2] - a[2]) + 0.5);
}

TEST(NavMesh, ClosedRoomsAreSeparateIslandsWithInfiniteDistance) {
  NavQuery q(Mesh(TwoRooms(4, 0)));
  EXPECT_EQ(q.mesh().num_islands(), 2);
  const NavPoint a = q.Snap({2, 0, 2}), b = q.Snap({6, 0, 2});
  ASSERT_TRUE(a.valid() && b.valid());
  EXPECT_NE(a.island, b.island);
  EXPECT_TRUE(std::isinf(q.GeodesicDistance(a, b)));
  std::vector<Vec3f> path{{0, 0, 0}};
  EXPECT_FALSE(q.Path(a, b, &path));
  EXPECT_TRUE(path.empty());
}

TEST(NavMesh, DoorNarrowerThanTheAgentIsClosed) {
  // 0.15 m < 2 * 0.1 m agent radius: no way through.
  NavQuery narrow(Mesh(TwoRooms(4, 0.15f)));
  EXPECT_TRUE(std::isinf(narrow.GeodesicDistance(Vec3f{2, 0, 2}, Vec3f{6, 0, 2})));
  // A 1 m door is open and the path through it is straight.
  NavQuery open(Mesh(TwoRooms(4, 1.0f)));
  EXPECT_NEAR(open.GeodesicDistance(Vec3f{2, 0, 2}, Vec3f{6, 0, 2}), 4.0, kTolerance);
}

TEST(NavMesh, CeilingsAndWallTopsAreNotWalkable) {
  SceneBuilder b("room_with_ceiling");
  RoomSpec spec;
  spec.x1 = 4;
  spec.z1 = 4;
  spec.floor_material = b.AddMaterial("floor", {100, 100, 100});
  spec.wall_material = b.AddMaterial("wall", {200, 200, 200});
  spec.ceiling = true;
  spec.ceiling_material = spec.wall_material;
  b.AddRoom(spec);
  NavQuery q(Mesh(b.Build()));
  // Only the floor: the ceiling faces down and 0.1 m wall tops erode away.
  EXPECT_EQ(q.mesh().num_islands(), 1);
  EXPECT_NEAR(q.mesh().island_area(0), 3.7 * 3.7, 0.5);
  EXPECT_LT(q.Snap({2, 2.7f, 2}).position[1], 1.0f);
}

TEST(NavMesh, OffMeshPointsDoNotSnap) {
  NavQuery q(Mesh(StraightCorridor(10, 1)));
  EXPECT_FALSE(q.Snap({50, 0, 50}).valid());
  EXPECT_FALSE(q.Snap({NAN, 0, 0}).valid());
  EXPECT_TRUE(std::isinf(q.GeodesicDistance(Vec3f{50, 0, 50}, Vec3f{1, 0, 0.5f})));
}

TEST(NavMesh, RandomPointsAreSeededAndOnTheIsland) {
  NavQuery q(Mesh(TwoRooms(4, 0)));
  Rng r1(7), r2(7);
  for (int i = 0; i < 200; ++i) {
    const NavPoint a = q.RandomPoint(&r1, 1);
    const NavPoint b = q.RandomPoint(&r2, 1);
    ASSERT_TRUE(a.valid());
    EXPECT_EQ(a, b);
    EXPECT_EQ(a.island, 1);
    EXPECT_EQ(q.mesh().island(a.poly), 1);
    const NavPoint s = q.Snap(a.position);
    EXPECT_EQ(s.island, 1);
    EXPECT_LT(std::abs(s.position[0] - a.position[0]) + std::abs(s.position[2] - a.position[2]),
              1e-3);
  }
  EXPECT_FALSE(q.RandomPoint(&r1, 5).valid());
}

TEST(NavMesh, CacheIsReusedAndRebuiltWhenStale) {
  testing::TempDir dir;
  const std::string path = (dir / "scene.navmesh").string();
  const Scene scene = StraightCorridor(10, 1);
  auto built = NavMesh::LoadOrBuild(scene, NavMeshConfig{}, path);
  ASSERT_TRUE(std::filesystem::exists(path));
  const auto size = std::filesystem::file_size(path);
  auto loaded = NavMesh::LoadOrBuild(scene, NavMeshConfig{}, path);
  EXPECT_EQ(loaded->key(), built->key());
  EXPECT_EQ(loaded->num_polygons(), built->num_polygons());
  NavQuery q(loaded);
  EXPECT_NEAR(q.GeodesicDistance(Vec3f{1, 0, 0.5f}, Vec3f{9, 0, 0.5f}), 8.0, kTolerance);
  // Another config rebuilds and overwrites.
  NavMeshConfig wide;
  wide.agent_radius_m = 0.3;
  auto rebuilt = NavMesh::LoadOrBuild(scene, wide, path);
  EXPECT_NE(rebuilt->key(), built->key());
  // A corrupt file is rebuilt, not an error.
  { std::ofstream(path, std::ios::binary | std::ios::trunc) << "garbage"; }
  auto again = NavMesh::LoadOrBuild(scene, NavMeshConfig{}, path);
  EXPECT_EQ(again->key(), built->key());
  EXPECT_EQ(std::filesystem::file_size(path), size);
}

}  // namespace
}  // namespace budvln::env
