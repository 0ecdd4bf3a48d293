#include "env/scene_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "env/nav_query.h"
#include "env/render/texture_bake.h"
#include "env/sample_scenes.h"
#include "env/scene_cache.h"
#include "scene_testing.h"
#include "testing.h"

namespace budvln::env {
namespace {

using scene_testing::ExpectSameScene;

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SceneIo, GlbRoundTripIsExactAndByteStable) {
  testing::TempDir dir;
  const Scene scene = RoomGrid(2, 3, 4);
  const std::string path = (dir / "grid.glb").string();
  SaveScene(scene, path);
  ASSERT_TRUE(std::filesystem::exists(SemanticPathFor(path)));
  EXPECT_EQ(ReadFile(path).substr(0, 4), "glTF");
  const Scene loaded = LoadScene(path);
  ExpectSameScene(scene, loaded);
  const std::string again = (dir / "again.glb").string();
  SaveScene(loaded, again);
  EXPECT_EQ(ReadFile(path), ReadFile(again));
  EXPECT_EQ(ReadFile(SemanticPathFor(path)), ReadFile(SemanticPathFor(again)));
}

TEST(SceneIo, ABakedSceneRoundTripsWithItsUvsAndImages) {
  testing::TempDir dir;
  const Scene scene = BakeTextures(RoomGrid(2, 3, 4), {1.f, 16});
  ASSERT_FALSE(scene.images.empty());
  const std::string path = (dir / "baked.glb").string();
  SaveScene(scene, path);
  const Scene loaded = LoadScene(path);
  ExpectSameScene(scene, loaded);
  EXPECT_EQ(scene.uvs, loaded.uvs);
  ASSERT_EQ(scene.images.size(), loaded.images.size());
  for (size_t i = 0; i < scene.images.size(); ++i) {
    ASSERT_EQ(scene.images[i].levels.size(), loaded.images[i].levels.size());
    for (size_t k = 0; k < scene.images[i].levels.size(); ++k) {
      EXPECT_EQ(scene.images[i].levels[k].rgb, loaded.images[i].levels[k].rgb) << i << " " << k;
    }
  }
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    EXPECT_EQ(scene.materials[m].image, loaded.materials[m].image);
  }
  const std::string again = (dir / "again.glb").string();
  SaveScene(loaded, again);
  EXPECT_EQ(ReadFile(path), ReadFile(again)) << "saving is deterministic with images too";
}

TEST(SceneIo, GlbWithoutSidecarLoadsGeometryAndColours) {
  testing::TempDir dir;
  const Scene scene = TwoRooms(4, 1);
  const std::string path = (dir / "rooms.glb").string();
  SaveScene(scene, path);
  std::filesystem::remove(SemanticPathFor(path));
  const Scene loaded = LoadScene(path);
  EXPECT_EQ(loaded.id, "rooms");
  EXPECT_EQ(loaded.triangles, scene.triangles);
  // Without its sidecar the file is a foreign one: habitat's rule takes a
  // bare .glb as Z up, (x, y, z) -> (x, z, -y); y_up leaves it as it is.
  ASSERT_EQ(loaded.vertices.size(), scene.vertices.size());
  for (size_t i = 0; i < scene.vertices.size(); ++i) {
    const Vec3f& v = scene.vertices[i];
    ASSERT_EQ(loaded.vertices[i], (Vec3f{v[0], v[2], -v[1]})) << i;
  }
  EXPECT_EQ(LoadScene(path, SceneFrame::kYUp).vertices, scene.vertices);
  ASSERT_EQ(loaded.materials.size(), scene.materials.size());
  // sRGB -> linear baseColorFactor -> sRGB is exact for 8-bit colours.
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    EXPECT_EQ(loaded.materials[i].rgb, scene.materials[i].rgb);
  }
  EXPECT_TRUE(loaded.rooms.empty());
}

TEST(SceneIo, MalformedFilesAreErrorsNamingTheFileAndField) {
  testing::TempDir dir;
  const std::string path = (dir / "s.glb").string();
  SaveScene(StraightCorridor(4, 1), path);
  const std::string side = SemanticPathFor(path);
  std::string text = ReadFile(side);
  const size_t at = text.find("\"texture\": \"planks\"");
  ASSERT_NE(at, std::string::npos);
  testing::WriteText(side, text.substr(0, at) + "\"texture\": 7" +
                               text.substr(at + std::string("\"texture\": \"planks\"").size()));
  try {
    LoadScene(path);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(side), std::string::npos) << msg;
    EXPECT_NE(msg.find("materials[0]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("texture"), std::string::npos) << msg;
  }
  testing::WriteText(side, "{ not json");
  EXPECT_THROW(LoadScene(path), Error);
  // A number too large for a double is an out_of_range from the parser, not a
  // parse_error; it is an Error all the same (the fuzzer found it).
  testing::WriteText(side, "{\"format\": 1e999}");
  try {
    LoadScene(path);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("invalid JSON"), std::string::npos) << e.what();
  }
  testing::WriteText(path, "not a glb at all");
  EXPECT_THROW(LoadScene(path), Error);
  EXPECT_THROW(LoadScene((dir / "missing.glb").string()), Error);
}

TEST(SceneCache, LoadsOnceSharesAndCachesTheNavmesh) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "sample");
  SaveScene(StraightCorridor(10, 1), (dir / "sample/corridor.glb").string());
  SceneCache cache(dir.path().string(), NavMeshConfig{});
  std::vector<std::shared_ptr<const LoadedScene>> got(4);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] { got[i] = cache.Get("sample/corridor.glb"); });
  }
  for (auto& t : threads) t.join();
  for (int i = 1; i < 4; ++i) EXPECT_EQ(got[i].get(), got[0].get());
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir / "sample/corridor.navmesh"));
  NavQuery q(got[0]->navmesh);
  EXPECT_NEAR(q.GeodesicDistance(Vec3f{1, 0, 0.5f}, Vec3f{9, 0, 0.5f}), 8.0, 0.02);
  // A missing scene is an error and is not cached.
  EXPECT_THROW(cache.Get("sample/missing.glb"), Error);
  EXPECT_EQ(cache.size(), 1u);
  auto inserted = cache.Insert("mem/rooms", TwoRooms(4, 1));
  EXPECT_EQ(cache.Get("mem/rooms").get(), inserted.get());
}

}  // namespace
}  // namespace budvln::env
