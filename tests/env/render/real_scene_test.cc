// habitat-sim's stage_floor1 (its stage config scales it by 2) as an agent
// meets it, when BUDVLN_REAL_DATA names a folder holding habitat-sim's test
// scenes under habitat-sim/scenes/ (docs/real-data.md): a navmesh built with
// habitat's default settings has a large main island whose geodesic
// distances behave, and both backends draw frames of it that show the floor
// (not blank, not all background, depth receding, shaded by the light at the
// eye that a scene without rooms gets, shading.h) and agree with each other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <vector>

#include "core/rng.h"
#include "env/nav_query.h"
#include "env/navmesh.h"
#include "env/scene_io.h"
#include "render_testing.h"

namespace budvln::env {
namespace {

namespace fs = std::filesystem;
using render_testing::Config;
using render_testing::RenderOne;

double StdDev(const std::vector<double>& v) {
  double mean = 0, sq = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (double x : v) sq += (x - mean) * (x - mean);
  return std::sqrt(sq / static_cast<double>(v.size()));
}

TEST(RealScene, StageFloor1HasAWalkableMainIslandAndFramesThatShowIt) {
  const char* real = std::getenv("BUDVLN_REAL_DATA");
  if (real == nullptr) GTEST_SKIP() << "BUDVLN_REAL_DATA is not set: stage_floor1 not read";
  const fs::path path = fs::path(real) / "habitat-sim" / "scenes" / "stage_floor1.glb";
  auto scene = std::make_shared<const Scene>(LoadScene(path.string(), SceneFrame::kHabitat));
  const auto mesh = NavMesh::Build(*scene, NavMeshConfig{});

  // The footprint of the scaled stage in the XZ plane bounds every island.
  const double footprint =
      (scene->bounds.max[0] - scene->bounds.min[0]) * (scene->bounds.max[2] - scene->bounds.min[2]);
  double total = 0;
  for (int i = 0; i < mesh->num_islands(); ++i) total += mesh->island_area(i);
  const int32_t main = mesh->largest_island();
  ASSERT_NE(main, kNoIsland) << "no walkable surface";
  const double main_area = mesh->island_area(main);
  std::printf(
      "stage_floor1: %d polygons, %d islands, walkable %.1f m^2 (main island %.1f m^2) "
      "of a %.1f m^2 footprint\n",
      mesh->num_polygons(), mesh->num_islands(), total, main_area, footprint);
  EXPECT_LE(total, footprint);
  EXPECT_GE(main_area, 0.25 * footprint) << "the floor is the scene's main walkable surface";
  EXPECT_GE(main_area, 0.9 * total) << "other islands are small (tops of furniture)";

  // Geodesic distances on the main island: finite, symmetric, never shorter
  // than the straight line between the two points.
  NavQuery query(mesh);
  Rng rng(7);
  std::vector<NavPoint> points;
  for (int i = 0; i < 24; ++i) points.push_back(query.RandomPoint(&rng, main));
  for (size_t i = 0; i + 1 < points.size(); i += 2) {
    const NavPoint& a = points[i];
    const NavPoint& b = points[i + 1];
    ASSERT_TRUE(a.valid() && b.valid());
    const double d = query.GeodesicDistance(a, b);
    ASSERT_TRUE(std::isfinite(d)) << "two points of one island are connected";
    EXPECT_NEAR(d, query.GeodesicDistance(b, a), 1e-3);
    const double straight = std::hypot(a.position[0] - b.position[0], a.position[1] - b.position[1],
                                       a.position[2] - b.position[2]);
    EXPECT_GE(d, straight - 1e-3);
  }

  // Frames from points of the main island at least 3 m inside the stage's
  // edge (nearer, an agent facing out looks past the floor's end), four
  // headings each, by both backends.
  std::vector<NavPoint> inside;
  for (int tries = 0; inside.size() < 8; ++tries) {
    ASSERT_LT(tries, 1000) << "hardly any of the main island is 3 m inside the edge";
    const NavPoint p = query.RandomPoint(&rng, main);
    const Vec3f& q = p.position;
    if (q[0] - scene->bounds.min[0] > 3 && scene->bounds.max[0] - q[0] > 3 &&
        q[2] - scene->bounds.min[2] > 3 && scene->bounds.max[2] - q[2] > 3) {
      inside.push_back(p);
    }
  }
  auto shared = SharedRenderScene(scene);
  auto embree = MakeRenderer(Config(kBackendEmbree, 64, 64), shared);
  auto osmesa = MakeRenderer(Config(kBackendOsmesa, 64, 64), shared);
  const float max_depth = static_cast<float>(embree->config().max_depth_m);
  int frames = 0;
  double worst_diff = 0;
  for (size_t i = 0; i < 8; ++i) {
    for (int h = 0; h < 4; ++h) {
      const Pose pose{inside[i].position, static_cast<float>(h * M_PI / 2)};
      const auto a = RenderOne(embree.get(), pose);
      const auto b = RenderOne(osmesa.get(), pose);
      std::vector<double> depth(a.depth.begin(), a.depth.end()), grey;
      std::set<uint32_t> colours;
      int hits = 0;
      for (size_t p = 0; p < a.depth.size(); ++p) {
        hits += a.depth[p] < max_depth;
        const uint8_t* c = &a.rgb[3 * p];
        colours.insert(c[0] << 16 | c[1] << 8 | c[2]);
        grey.push_back((c[0] + c[1] + c[2]) / 3.0);
      }
      SCOPED_TRACE(::testing::Message() << "point " << i << " heading " << h);
      // Below the horizon the floor is in range out to max_depth (the rows
      // near the horizon are farther): between a quarter and half the view.
      EXPECT_GE(hits, static_cast<int>(a.depth.size() / 4));
      EXPECT_GT(StdDev(depth), 0.05) << "depth varies (a floor recedes)";
      EXPECT_GT(colours.size(), 8u) << "the floor is shaded, not one flat colour";
      EXPECT_GT(StdDev(grey), 2.0);
      const double diff = render_testing::MeanAbsDiff(a.rgb, b.rgb);
      worst_diff = std::max(worst_diff, diff);
      EXPECT_LT(diff, 1.0) << "the backends agree (as on generated houses)";
      ++frames;
    }
  }
  EXPECT_EQ(frames, 32);
  std::printf("largest mean |rgb difference| of the backends: %.3f\n", worst_diff);
}

}  // namespace
}  // namespace budvln::env
