// Scene packs (scene_pack.h): a textured foreign .glb is packed on its first
// load and read back from the pack on later loads, exactly; a stale,
// corrupt or truncated pack is never used; bad packs are one-line errors.
#include "env/scene_pack.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/run_dir.h"
#include "env/render/image_io.h"
#include "env/scene_frame.h"
#include "env/scene_io.h"
#include "scene_testing.h"
#include "testing.h"

namespace budvln::env {
namespace {

namespace fs = std::filesystem;
using scene_testing::ExpectSameScene;

void Pad(std::string* s, char with) {
  while (s->size() % 4 != 0) s->push_back(with);
}

template <typename T>
void Put(std::string* s, T v) {
  s->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

// A .glb (glTF binary container) of a textured quad: positions, uvs and
// indices, and `png` embedded through a bufferView as its base colour.
// With `image_uri` set, the image is that file beside the .glb instead.
std::string TexturedQuadGlb(const std::string& png, const std::string& image_uri = "") {
  std::string bin;
  const float positions[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const float uvs[8] = {0, 1, 1, 1, 1, 0, 0, 0};
  const uint16_t indices[6] = {0, 1, 2, 0, 2, 3};
  bin.append(reinterpret_cast<const char*>(positions), sizeof(positions));  // 0..47
  bin.append(reinterpret_cast<const char*>(uvs), sizeof(uvs));              // 48..79
  bin.append(reinterpret_cast<const char*>(indices), sizeof(indices));      // 80..91
  bin += png;                                                               // 92..
  Pad(&bin, '\0');
  std::string json =
      R"({"asset": {"version": "2.0"},
    "buffers": [{"byteLength": )" +
      std::to_string(bin.size()) + R"(}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                    {"buffer": 0, "byteOffset": 80, "byteLength": 12},
                    {"buffer": 0, "byteOffset": 92, "byteLength": )" +
      std::to_string(png.size()) + R"(}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "images": [)" +
      (image_uri.empty() ? std::string(R"({"bufferView": 3, "mimeType": "image/png"})")
                         : R"({"uri": ")" + image_uri + R"("})") +
      R"(],
    "textures": [{"source": 0}],
    "materials": [{"name": "poster", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2,
                                "material": 0}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]})";
  Pad(&json, ' ');
  std::string glb;
  Put<uint32_t>(&glb, 0x46546C67);  // "glTF"
  Put<uint32_t>(&glb, 2);
  Put<uint32_t>(&glb, static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  Put<uint32_t>(&glb, static_cast<uint32_t>(json.size()));
  Put<uint32_t>(&glb, 0x4E4F534A);  // "JSON"
  glb += json;
  Put<uint32_t>(&glb, static_cast<uint32_t>(bin.size()));
  Put<uint32_t>(&glb, 0x004E4942);  // "BIN\0"
  glb += bin;
  return glb;
}

// A 4x4 PNG of distinct colours, as bytes.
std::string Png(const fs::path& dir) {
  std::vector<uint8_t> rgb;
  for (int i = 0; i < 16; ++i) {
    rgb.insert(rgb.end(), {static_cast<uint8_t>(16 * i), static_cast<uint8_t>(255 - 16 * i), 77});
  }
  const fs::path path = dir / "poster.png";
  WritePng(path.string(), rgb, 4, 4);
  return ReadFile(path);
}

TEST(ScenePack, ATexturedGlbIsPackedOnceAndReadBackFromThePack) {
  testing::TempDir dir;
  const fs::path glb = dir.path() / "poster.glb";
  testing::WriteText(glb.string(), TexturedQuadGlb(Png(dir.path())));
  const fs::path pack = ScenePackPathFor(glb.string());
  EXPECT_EQ(pack.filename(), "poster.scenepack");

  const Scene first = LoadScene(glb.string(), SceneFrame::kHabitat);
  ASSERT_EQ(first.images.size(), 1u);
  EXPECT_EQ(first.images[0].levels[0].width, 4);
  ASSERT_TRUE(fs::exists(pack)) << "a textured .glb is packed";
  ExpectSameScene(LoadScene(glb.string(), SceneFrame::kHabitat), first);

  // The pack, not the .glb, is what a later load reads: a pack of the same
  // key with another material name comes back with that name.
  const std::string bytes = ReadFile(glb);
  const uint64_t key = ScenePackKey({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()},
                                    StageFrameFor(glb.string(), SceneFrame::kHabitat));
  Scene renamed = first;
  renamed.materials[0].name = "from the pack";
  testing::WriteText(pack.string(), EncodeScenePack(renamed, key));
  EXPECT_EQ(LoadScene(glb.string(), SceneFrame::kHabitat).materials[0].name, "from the pack");
  // Another placement is another key: the pack is stale and rewritten.
  const Scene y_up = LoadScene(glb.string(), SceneFrame::kYUp);
  EXPECT_EQ(y_up.materials[0].name, "poster");
  EXPECT_NE(y_up.vertices, first.vertices) << "the bare-glb rule turned the habitat load";
  // A corrupt pack is ignored and rewritten.
  testing::WriteText(pack.string(), "BVSP garbage");
  ExpectSameScene(LoadScene(glb.string(), SceneFrame::kHabitat), first);
  EXPECT_EQ(ReadFile(pack), EncodeScenePack(first, key));
}

TEST(ScenePack, MalformedPacksAreOneLineErrorsAndNeverMisread) {
  testing::TempDir dir;
  const fs::path glb = dir.path() / "poster.glb";
  testing::WriteText(glb.string(), TexturedQuadGlb(Png(dir.path())));
  const Scene scene = LoadScene(glb.string(), SceneFrame::kYUp);
  const std::string good = EncodeScenePack(scene, 42);
  const auto decode = [](const std::string& b, uint64_t key) {
    return DecodeScenePack({reinterpret_cast<const uint8_t*>(b.data()), b.size()}, key, "x.pack");
  };
  ExpectSameScene(decode(good, 42), scene);
  // Every field round-trips, the ones this quad lacks too.
  Scene full = scene;
  full.normals.assign(full.vertices.size(), Vec3f{0.f, 0.6f, 0.8f});
  full.colors.assign(full.vertices.size(), Vec3f{0.5f, 0.25f, 1.f});
  full.triangle_object = {7, -1};
  full.materials[0].texture = Texture::kTiles;
  full.images[0].wrap_v = Wrap::kMirror;
  ExpectSameScene(decode(EncodeScenePack(full, 42), 42), full);
  const auto error_of = [&](const std::string& b, uint64_t key) {
    try {
      decode(b, key);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(good, 43).find("another file"), std::string::npos);
  // Every truncation is an error, never a crash or a shorter scene.
  for (size_t n = 0; n < good.size(); n += 7) {
    const std::string e = error_of(good.substr(0, n), 42);
    EXPECT_NE(e.find("x.pack"), std::string::npos) << "truncated to " << n;
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
  // A triangle naming a vertex that does not exist.
  Scene bad = scene;
  bad.triangles[0][1] = 99;
  EXPECT_NE(error_of(EncodeScenePack(bad, 42), 42).find("vertex 99"), std::string::npos);
  // A material naming an image that does not exist.
  bad = scene;
  bad.materials[0].image = 5;
  EXPECT_NE(error_of(EncodeScenePack(bad, 42), 42).find("image 5"), std::string::npos);
  EXPECT_FALSE(error_of(good + "x", 42).empty()) << "trailing bytes";
  // A mip chain that does not halve (GL could not draw it).
  bad = scene;
  bad.images[0].levels[1].width = 3;
  bad.images[0].levels[1].rgb.resize(3 * 3 * bad.images[0].levels[1].height);
  EXPECT_NE(error_of(EncodeScenePack(bad, 42), 42).find("level 1"), std::string::npos);
  // A uv that is not a number.
  bad = scene;
  bad.uvs[0][0] = std::nanf("");
  EXPECT_NE(error_of(EncodeScenePack(bad, 42), 42).find("not finite"), std::string::npos);
}

TEST(ScenePack, AGlbWhoseImageIsAnotherFileIsNotPacked) {
  // The key covers the .glb's bytes only: a changed poster.png beside it
  // would leave a pack stale, so none is made.
  testing::TempDir dir;
  const fs::path glb = dir.path() / "poster.glb";
  Png(dir.path());
  testing::WriteText(glb.string(), TexturedQuadGlb("", "poster.png"));
  const Scene scene = LoadScene(glb.string(), SceneFrame::kHabitat);
  ASSERT_EQ(scene.images.size(), 1u) << "the external image is read";
  EXPECT_FALSE(fs::exists(ScenePackPathFor(glb.string())));
}

}  // namespace
}  // namespace budvln::env
