// habitat-sim's .navmesh files (env/habitat_navmesh.h): ours written and
// read back give the same mesh and distances; malformed files are errors
// naming the file and the problem; and, when BUDVLN_REAL_DATA names the
// shared data folder, habitat's own test navmeshes load with their islands.
#include "env/habitat_navmesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/rng.h"
#include "core/run_dir.h"
#include "env/nav_query.h"
#include "env/navmesh.h"
#include "env/sample_scenes.h"
#include "env/scene_cache.h"
#include "env/scene_io.h"
#include "testing.h"

namespace budvln::env {
namespace {

namespace fs = std::filesystem;

std::string ErrorOf(const std::string& bytes, const std::string& file = "x.navmesh") {
  try {
    ParseHabitatNavMesh(bytes, file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(HabitatNavMesh, OursRoundTripsWithTheSameDistances) {
  testing::TempDir dir;
  const auto built = NavMesh::Build(TwoRooms(6, 1.2f), NavMeshConfig{});
  const std::string path = (dir.path() / "two_rooms.navmesh").string();
  built->SaveHabitat(path);
  const HabitatNavMesh file = ReadHabitatNavMesh(path);
  EXPECT_EQ(file.version, 2);
  ASSERT_TRUE(file.settings.has_value());
  EXPECT_FLOAT_EQ(file.settings->agent_radius_m, NavMeshConfig{}.agent_radius_m);
  const auto loaded = NavMesh::LoadHabitat(path, NavMeshConfig{});
  EXPECT_EQ(loaded->num_polygons(), built->num_polygons());
  EXPECT_EQ(loaded->num_islands(), built->num_islands());
  NavQuery a(built), b(loaded);
  Rng rng(3);
  for (int i = 0; i < 5; ++i) {
    const Vec3f p = a.RandomPoint(&rng).position, q = a.RandomPoint(&rng).position;
    EXPECT_EQ(a.GeodesicDistance(p, q), b.GeodesicDistance(p, q)) << i;
  }
  // Written again, the same bytes.
  const std::string again = (dir.path() / "again.navmesh").string();
  loaded->SaveHabitat(again);
  EXPECT_TRUE(ReadFile(path) == ReadFile(again));
}

TEST(HabitatNavMesh, MalformedFilesAreErrorsNamingFileAndProblem) {
  testing::TempDir dir;
  const std::string path = (dir.path() / "m.navmesh").string();
  NavMesh::Build(StraightCorridor(5, 1.5f), NavMeshConfig{})->SaveHabitat(path);
  const std::string good = ReadFile(path);
  ASSERT_EQ(ErrorOf(good), "");
  EXPECT_NE(ErrorOf("MSET").find("x.navmesh: not a habitat navmesh"), std::string::npos);
  std::string v3 = good;
  const int32_t three = 3;
  std::memcpy(&v3[4], &three, 4);
  EXPECT_NE(ErrorOf(v3).find("version 3, habitat writes 1 or 2"), std::string::npos) << ErrorOf(v3);
  std::string two_tiles = good;
  const int32_t two = 2;
  std::memcpy(&two_tiles[8], &two, 4);
  EXPECT_NE(ErrorOf(two_tiles).find("2 tiles"), std::string::npos);
  EXPECT_NE(ErrorOf(good.substr(0, 30)).find("ends inside"), std::string::npos);
  EXPECT_NE(ErrorOf(good.substr(0, good.size() - 4)).find("the tile claims"), std::string::npos);
  // A tile whose polygon count runs past its data: caught before Detour.
  std::string lying = good;
  const size_t tile = 40 + 56 + 8;
  int32_t polys = 0;
  std::memcpy(&polys, &lying[tile + 24], 4);  // dtMeshHeader::polyCount
  polys += 1000;
  std::memcpy(&lying[tile + 24], &polys, 4);
  EXPECT_NE(ErrorOf(lying).find("the header's counts make"), std::string::npos) << ErrorOf(lying);
  for (const std::string& e : {ErrorOf(v3), ErrorOf(lying)}) {
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
}

// env.navmesh.source: habitat's file beside a scene is used (auto, habitat)
// and never overwritten (build builds without caching); our own cache in
// that name is not habitat's (habitat then fails naming the file).
TEST(HabitatNavMesh, SourceChoosesHabitatsFileOrABuildAndNeverOverwritesIt) {
  testing::TempDir dir;
  const Scene scene = TwoRooms(6, 1.2f);
  const std::string glb = (dir.path() / "rooms.glb").string();
  SaveScene(scene, glb);
  // habitat's file, built for a wider agent: told apart by its walkable area.
  NavMeshConfig wide;
  wide.agent_radius_m = 0.3;
  const auto habitat = NavMesh::Build(scene, wide);
  habitat->SaveHabitat(NavMeshPathFor(glb));
  const std::string bytes = ReadFile(NavMeshPathFor(glb));
  const auto area = [](const std::shared_ptr<const NavMesh>& m) {
    return m->island_area(m->largest_island());
  };
  const double built_area = area(NavMesh::Build(scene, NavMeshConfig{}));
  ASSERT_GT(built_area, area(habitat) + 0.5);
  NavMeshConfig c;
  for (const char* source : {"auto", "habitat"}) {
    c.source = source;
    EXPECT_DOUBLE_EQ(area(NavMeshOf(scene, glb, c)), area(habitat)) << source;
  }
  c.source = "build";
  EXPECT_DOUBLE_EQ(area(NavMeshOf(scene, glb, c)), built_area);
  EXPECT_TRUE(ReadFile(NavMeshPathFor(glb)) == bytes) << "habitat's file was overwritten";
  // Without habitat's file: auto builds and caches in our format, which
  // `habitat` refuses, naming the file.
  fs::remove(NavMeshPathFor(glb));
  c.source = "auto";
  EXPECT_DOUBLE_EQ(area(NavMeshOf(scene, glb, c)), built_area);
  ASSERT_TRUE(fs::exists(NavMeshPathFor(glb)));
  EXPECT_FALSE(IsHabitatNavMeshFile(NavMeshPathFor(glb)));
  c.source = "habitat";
  try {
    NavMeshOf(scene, glb, c);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(NavMeshPathFor(glb)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a habitat-sim .navmesh"), std::string::npos)
        << e.what();
  }
}

TEST(HabitatNavMesh, HabitatsTestNavmeshesLoad) {
  const char* real = std::getenv("BUDVLN_REAL_DATA");
  if (real == nullptr) GTEST_SKIP() << "BUDVLN_REAL_DATA is not set: habitat's navmeshes not read";
  for (const char* name : {"apartment_1.navmesh", "van-gogh-room.navmesh"}) {
    const fs::path path = fs::path(real) / "habitat-test-scenes" / name;
    const HabitatNavMesh file = ReadHabitatNavMesh(path.string());
    EXPECT_EQ(file.version, 1) << name;  // written before the settings block existed
    EXPECT_FALSE(file.settings.has_value()) << name;
    const auto mesh = NavMesh::LoadHabitat(path.string(), NavMeshConfig{});
    // The loaded tile is the file's: its polygon count is the one the tile's
    // own header states (van-gogh-room's single room is 10 polygons).
    ASSERT_GE(file.tile.size(), 28u) << name;
    int32_t poly_count = 0;
    std::memcpy(&poly_count, file.tile.data() + 24, 4);  // dtMeshHeader::polyCount
    EXPECT_GT(poly_count, 0) << name;
    EXPECT_EQ(mesh->num_polygons(), poly_count) << name;
    EXPECT_GE(mesh->num_islands(), 1) << name;
    EXPECT_GT(mesh->island_area(mesh->largest_island()), 1.0) << name;
    // Two points of its largest island are joined by a path.
    NavQuery q(mesh);
    Rng rng(1);
    const NavPoint a = q.RandomPoint(&rng, mesh->largest_island());
    const NavPoint b = q.RandomPoint(&rng, mesh->largest_island());
    ASSERT_TRUE(a.valid() && b.valid()) << name;
    EXPECT_TRUE(std::isfinite(q.GeodesicDistance(a, b))) << name;
  }
}

}  // namespace
}  // namespace budvln::env
