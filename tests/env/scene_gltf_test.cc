// Foreign glTF files as a viewer sees them (node tree, transforms, strips and
// fans) and placed in the world frame by env.scene_frame (scene_frame.h);
// then habitat-sim's own test scenes when BUDVLN_REAL_DATA names them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "env/render/image_io.h"
#include "env/scene_frame.h"
#include "env/scene_io.h"
#include "testing.h"

namespace budvln::env {
namespace {

namespace fs = std::filesystem;

// A .gltf (JSON) with its buffer in `<stem>.bin`: a triangle (accessor 0:
// (0,0,0), (1,0,0), (0,1,0)) and a quad's four corners (accessor 1:
// (0,0,0), (1,0,0), (0,1,0), (1,1,0)); `meshes` and `nodes` are the JSON
// arrays, `scenes` the rest of the top-level object.
std::string WriteGltf(const fs::path& dir, const std::string& stem, const std::string& meshes,
                      const std::string& nodes, const std::string& rest) {
  const std::vector<float> values = {0, 0, 0, 1, 0, 0, 0, 1, 0,  // triangle
                                     0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  std::string bin(values.size() * sizeof(float), '\0');
  std::memcpy(bin.data(), values.data(), bin.size());
  testing::WriteText((dir / (stem + ".bin")).string(), bin);
  const std::string json = R"({"asset": {"version": "2.0"},
    "buffers": [{"uri": ")" +
                           stem + R"(.bin", "byteLength": 84}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 48}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]}],
    "meshes": )" + meshes + R"(, "nodes": )" +
                           nodes + rest + "}";
  const fs::path path = dir / (stem + ".gltf");
  testing::WriteText(path.string(), json);
  return path.string();
}

const char* kOneTriangle = R"([{"primitives": [{"attributes": {"POSITION": 0}}]}])";

void ExpectNear(const Vec3f& got, const Vec3f& want, const std::string& what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], 1e-5) << what << " axis " << i;
}

// The normal's direction of triangle t (unnormalised).
Vec3f Normal(const Scene& s, size_t t) {
  const Vec3f a = s.vertices[s.triangles[t][0]], b = s.vertices[s.triangles[t][1]],
              c = s.vertices[s.triangles[t][2]];
  const Vec3f u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}

TEST(SceneGltf, NodeTreeTransformsStripsAndFansAreWhereAViewerPutsThem) {
  testing::TempDir dir;
  // Mesh 0: the triangle; 1: the quad as a strip; 2: the quad as a fan and
  // as points (skipped). Node 0 (moved by +10 x) holds node 1 (mesh 0,
  // turned 90 degrees about +Y and scaled by 2); node 2 places mesh 0 again
  // by a matrix (+5 y); node 3 mirrors the strip (scale -1 x); node 4 the
  // fan; node 5 is in no scene.
  const std::string path = WriteGltf(dir.path(), "tree",
                                     R"([{"primitives": [{"attributes": {"POSITION": 0}}]},
          {"primitives": [{"attributes": {"POSITION": 1}, "mode": 5}]},
          {"primitives": [{"attributes": {"POSITION": 1}, "mode": 6},
                          {"attributes": {"POSITION": 1}, "mode": 0}]}])",
                                     R"([{"translation": [10, 0, 0], "children": [1]},
          {"mesh": 0, "rotation": [0, 0.70710678, 0, 0.70710678], "scale": [2, 2, 2]},
          {"mesh": 0, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,5,0,1]},
          {"mesh": 1, "scale": [-1, 1, 1]},
          {"mesh": 2},
          {"mesh": 0, "translation": [100, 0, 0]}])",
                                     R"(, "scenes": [{"nodes": [0, 2, 3, 4]}], "scene": 0)");
  const Scene s = LoadScene(path, SceneFrame::kYUp);
  ASSERT_EQ(s.vertices.size(), 3u + 3 + 4 + 4);
  ASSERT_EQ(s.triangles.size(), 1u + 1 + 2 + 2);
  // Node 1: world = (10, 0, 0) + 2 * R_y(90) p, R_y(90): (x, y, z) -> (z, y, -x).
  ExpectNear(s.vertices[0], {10, 0, 0}, "node 1 v0");
  ExpectNear(s.vertices[1], {10, 0, -2}, "node 1 v1");
  ExpectNear(s.vertices[2], {10, 2, 0}, "node 1 v2");
  // Node 2: the same mesh again, 5 up.
  ExpectNear(s.vertices[3], {0, 5, 0}, "node 2 v0");
  ExpectNear(s.vertices[5], {0, 6, 0}, "node 2 v2");
  // Node 3: the strip's two triangles, mirrored in x, still facing +z as the
  // unmirrored strip does (the winding is turned back).
  ExpectNear(s.vertices[7], {-1, 0, 0}, "node 3 v1");
  for (size_t t : {2, 3}) {
    EXPECT_GT(Normal(s, t)[2], 0) << "strip triangle " << t;
    EXPECT_GT(std::abs(Normal(s, t)[2]), 0.9f);
  }
  // Strip (0,1,2), (2,1,3) and fan (0,1,2), (0,2,3) of the quad's corners.
  const uint32_t q = 6, f = 10;  // first vertex of node 3's and node 4's copies
  EXPECT_EQ(s.triangles[4], (std::array<uint32_t, 3>{f + 0, f + 1, f + 2}));
  EXPECT_EQ(s.triangles[5], (std::array<uint32_t, 3>{f + 0, f + 2, f + 3}));
  EXPECT_EQ(s.triangles[2], (std::array<uint32_t, 3>{q + 0, q + 2, q + 1}));  // mirrored
  EXPECT_EQ(s.triangles[3], (std::array<uint32_t, 3>{q + 2, q + 3, q + 1}));
  for (const Vec3f& v : s.vertices) EXPECT_LT(v[0], 50) << "node 5 is in no scene";
  EXPECT_NEAR(s.bounds.max[0], 10, 1e-5);
  EXPECT_NEAR(s.bounds.max[1], 6, 1e-5);
}

TEST(SceneGltf, FrameRulesPlaceAFileInTheWorld) {
  testing::TempDir dir;
  const std::string path = WriteGltf(dir.path(), "room", kOneTriangle, R"([{"mesh": 0}])",
                                     R"(, "scenes": [{"nodes": [0]}])");
  // A bare file is a Z-up (Matterport) mesh: (x, y, z) -> (x, z, -y).
  const Scene bare = LoadScene(path, SceneFrame::kHabitat);
  ExpectNear(bare.vertices[1], {1, 0, 0}, "bare v1");
  ExpectNear(bare.vertices[2], {0, 0, -1}, "bare v2");
  ExpectNear(LoadScene(path, SceneFrame::kYUp).vertices[2], {0, 1, 0}, "y_up v2");
  // A stage config beside it: Y up, scaled by 2 (habitat's stage_floor1).
  const std::string config = (dir / "room.stage_config.json").string();
  testing::WriteText(config, R"({"up": [0, 1, 0], "front": [0, 0, -1], "scale": [2, 2, 2],
                                 "origin": [5, 5, 5]})");
  const Scene staged = LoadScene(path, SceneFrame::kHabitat);
  ExpectNear(staged.vertices[1], {2, 0, 0}, "staged v1 (origin not applied)");
  ExpectNear(staged.vertices[2], {0, 2, 0}, "staged v2");
  EXPECT_EQ(StageFrameFor(path, SceneFrame::kHabitat).source, config);
  // z_up ignores the config; a config naming only the scale keeps Y up.
  ExpectNear(LoadScene(path, SceneFrame::kZUp).vertices[2], {0, 0, -1}, "z_up v2");
  testing::WriteText(config, R"({"scale": [1, 3, 1]})");
  ExpectNear(LoadScene(path, SceneFrame::kHabitat).vertices[2], {0, 3, 0}, "scale only");
  // Up [0,0,1] with front [0,1,0] stated: the bare rule, from the config.
  testing::WriteText(config, R"({"up": [0, 0, 1], "front": [0, 1, 0]})");
  ExpectNear(LoadScene(path, SceneFrame::kHabitat).vertices[2], {0, 0, -1}, "z-up config");
  // Up and front that are not orthogonal: one line naming the config.
  testing::WriteText(config, R"({"up": [0, 1, 0], "front": [0, 1, 0]})");
  try {
    LoadScene(path, SceneFrame::kHabitat);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(config), std::string::npos) << msg;
    EXPECT_NE(msg.find("orthogonal"), std::string::npos) << msg;
  }
  testing::WriteText(config, R"({"scale": [1, -1, 1]})");
  EXPECT_THROW(LoadScene(path, SceneFrame::kHabitat), Error);
  EXPECT_EQ(SceneFrameOf("z_up"), SceneFrame::kZUp);
  EXPECT_THROW(SceneFrameOf("x_up"), Error);
}

// ToFile and NormalToFile undo ToWorld and NormalToWorld, for a rotated,
// unevenly scaled stage and for the Z-up stage, where the round trip is
// exact (the rotation permutes and negates axes).
TEST(SceneGltf, WritingInAFrameUndoesPlacingInIt) {
  StageFrame tilted;
  tilted.up = {0, 0.6, 0.8};
  tilted.front = {0, 0.8, -0.6};
  tilted.scale = {2, 0.5, 3};
  tilted.rotation = RotationToWorld(tilted.up, tilted.front, "tilted");
  const StageFrame z_up = ZUpFrame("test");
  EXPECT_EQ(z_up.ToFile({1.f, 2.f, 3.f}), (Vec3f{1.f, -3.f, 2.f}));
  for (const Vec3f& p : {Vec3f{1.5f, -2.25f, 7.f}, Vec3f{-0.3f, 0.1f, 9.f}}) {
    EXPECT_EQ(z_up.ToFile(z_up.ToWorld(p)), p);
    ExpectNear(tilted.ToFile(tilted.ToWorld(p)), p, "tilted round trip");
  }
  const Vec3f n{0.f, 0.6f, 0.8f};
  ExpectNear(tilted.NormalToFile(tilted.NormalToWorld(n)), n, "tilted normal");
  ExpectNear(z_up.NormalToFile(z_up.NormalToWorld(n)), n, "z-up normal");
  EXPECT_EQ(tilted.NormalToFile({0.f, 0.f, 0.f}), (Vec3f{0.f, 0.f, 0.f}));
}

TEST(SceneGltf, CyclesMissingNodesAndRequiredExtensionsAreOneLineErrors) {
  testing::TempDir dir;
  const auto error_of = [&](const std::string& nodes, const std::string& rest) {
    try {
      LoadScene(WriteGltf(dir.path(), "bad", kOneTriangle, nodes, rest), SceneFrame::kYUp);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string cycle = error_of(R"([{"children": [1]}, {"children": [0], "mesh": 0}])",
                                     R"(, "scenes": [{"nodes": [0]}])");
  EXPECT_NE(cycle.find("cycle"), std::string::npos) << cycle;
  const std::string missing = error_of(R"([{"children": [7]}])", R"(, "scenes": [{"nodes": [0]}])");
  EXPECT_NE(missing.find("node 7"), std::string::npos) << missing;
  const std::string ext = error_of(R"([{"mesh": 0}])", R"(, "scenes": [{"nodes": [0]}],
      "extensionsUsed": ["KHR_draco_mesh_compression"],
      "extensionsRequired": ["KHR_draco_mesh_compression"])");
  EXPECT_NE(ext.find("KHR_draco_mesh_compression"), std::string::npos) << ext;
  EXPECT_NE(ext.find("bad.gltf"), std::string::npos) << ext;
  // Indices of floats (accessor 1) are not glTF: refused, not cast (the
  // fuzzer's find: -1.0f read as an unsigned index is undefined).
  std::string float_indices;
  try {
    LoadScene(WriteGltf(dir.path(), "bad",
                        R"([{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}])",
                        R"([{"mesh": 0}])", R"(, "scenes": [{"nodes": [0]}])"),
              SceneFrame::kYUp);
  } catch (const Error& e) {
    float_indices = e.what();
  }
  EXPECT_NE(float_indices.find("indices accessor 1"), std::string::npos) << float_indices;
  for (const std::string& e : {cycle, missing, ext, float_indices}) {
    EXPECT_FALSE(e.empty());
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
}

// A quad with NORMAL, TEXCOORD_0 and COLOR_0 (normalised unsigned shorts) and
// a material whose baseColorTexture is `image_uri` (a PNG beside the file)
// with baseColorFactor (0.5, 1, 1) and clamp / mirrored-repeat wraps; its
// node scales y by 3. `color_type` is COLOR_0's accessor type.
std::string WriteAttributedGltf(const fs::path& dir, const std::string& image_uri,
                                const std::string& color_type = "VEC4") {
  std::string bin;
  const auto put = [&bin](const void* p, size_t n) { bin.append(static_cast<const char*>(p), n); };
  const float positions[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const float n = 1.f / std::sqrt(0.6f * 0.6f + 0.8f * 0.8f);
  const float normals[12] = {0, 0.6f * n, 0.8f * n, 0, 0.6f * n, 0.8f * n,
                             0, 0.6f * n, 0.8f * n, 0, 0.6f * n, 0.8f * n};
  const float uvs[8] = {0, 1, 1, 1, 1, 0, 0, 0};
  const uint16_t colors[16] = {65535, 0, 0,     65535, 0,     65535, 0,     65535,
                               0,     0, 65535, 65535, 65535, 65535, 65535, 65535};
  const uint16_t indices[6] = {0, 1, 2, 0, 2, 3};
  put(positions, sizeof(positions));  // 0..47
  put(normals, sizeof(normals));      // 48..95
  put(uvs, sizeof(uvs));              // 96..127
  put(colors, sizeof(colors));        // 128..159
  put(indices, sizeof(indices));      // 160..171
  testing::WriteText((dir / "attributed.bin").string(), bin);
  const std::string json = R"({"asset": {"version": "2.0"},
    "buffers": [{"uri": "attributed.bin", "byteLength": 172}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 96, "byteLength": 32},
                    {"buffer": 0, "byteOffset": 128, "byteLength": 32},
                    {"buffer": 0, "byteOffset": 160, "byteLength": 12}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
      {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
      {"bufferView": 3, "componentType": 5123, "normalized": true, "count": 4, "type": ")" +
                           color_type + R"("},
      {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "images": [{"uri": ")" +
                           image_uri + R"("}],
    "samplers": [{"wrapS": 33071, "wrapT": 33648}],
    "textures": [{"source": 0, "sampler": 0}],
    "materials": [{"name": "painted", "pbrMetallicRoughness": {
       "baseColorFactor": [0.5, 1, 1, 1], "baseColorTexture": {"index": 0}}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2,
                                               "COLOR_0": 3}, "indices": 4, "material": 0}]}],
    "nodes": [{"mesh": 0, "scale": [1, 3, 1]}],
    "scenes": [{"nodes": [0]}]})";
  const fs::path path = dir / "attributed.gltf";
  testing::WriteText(path.string(), json);
  return path.string();
}

TEST(SceneGltf, NormalsUvsColoursAndTexturesAreReadAsTheFileHasThem) {
  testing::TempDir dir;
  // A 4x2 white PNG: the factor halves its red in linear light (sRGB 188).
  WritePng((dir.path() / "white.png").string(), std::vector<uint8_t>(4 * 2 * 3, 255), 4, 2);
  const Scene s = LoadScene(WriteAttributedGltf(dir.path(), "white.png"), SceneFrame::kYUp);
  ASSERT_EQ(s.vertices.size(), 4u);
  ASSERT_EQ(s.normals.size(), 4u);
  ASSERT_EQ(s.uvs.size(), 4u);
  ASSERT_EQ(s.colors.size(), 4u);
  // The node scales y by 3: normals go by the inverse transpose, so
  // (0, 0.6, 0.8) becomes (0, 0.2, 0.8) normalised, not (0, 1.8, 0.8).
  const float len = std::sqrt(0.2f * 0.2f + 0.8f * 0.8f);
  ExpectNear(s.normals[0], {0.f, 0.2f / len, 0.8f / len}, "normal");
  ExpectNear(s.vertices[2], {1.f, 3.f, 0.f}, "scaled vertex");
  EXPECT_EQ(s.uvs[2], (std::array<float, 2>{1.f, 0.f}));
  // COLOR_0 is linear in the file; stored sRGB-encoded: 1 -> 1, 0 -> 0.
  ExpectNear(s.colors[0], {1.f, 0.f, 0.f}, "red vertex");
  ExpectNear(s.colors[3], {1.f, 1.f, 1.f}, "white vertex");
  ASSERT_EQ(s.images.size(), 1u);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].image, 0);
  const TextureImage& image = s.images[0];
  EXPECT_EQ(image.wrap_u, Wrap::kClamp);
  EXPECT_EQ(image.wrap_v, Wrap::kMirror);
  ASSERT_EQ(image.levels.size(), 3u);  // 4x2, 2x1, 1x1
  EXPECT_EQ(image.levels[0].width, 4);
  EXPECT_EQ(image.levels[0].height, 2);
  EXPECT_EQ(image.levels[0].rgb[0], 188);
  EXPECT_EQ(image.levels[0].rgb[1], 255);
  EXPECT_EQ(image.levels[2].rgb[0], 188);
}

TEST(SceneGltf, BadImagesAndAttributesAreOneLineErrorsNamingTheFile) {
  testing::TempDir dir;
  const auto error_of = [&](const std::string& image, const std::string& color_type) {
    try {
      LoadScene(WriteAttributedGltf(dir.path(), image, color_type), SceneFrame::kYUp);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string missing = error_of("nowhere.png", "VEC4");
  EXPECT_NE(missing.find("attributed.gltf"), std::string::npos) << missing;
  EXPECT_NE(missing.find("nowhere.png"), std::string::npos) << missing;
  testing::WriteText((dir.path() / "garbage.png").string(), "not an image at all");
  const std::string garbage = error_of("garbage.png", "VEC4");
  EXPECT_NE(garbage.find("attributed.gltf"), std::string::npos) << garbage;
  EXPECT_NE(garbage.find("decode"), std::string::npos) << garbage;
  WritePng((dir.path() / "ok.png").string(), std::vector<uint8_t>(3, 9), 1, 1);
  const std::string scalar_colour = error_of("ok.png", "SCALAR");
  EXPECT_NE(scalar_colour.find("COLOR_0"), std::string::npos) << scalar_colour;
  for (const std::string& e : {missing, garbage, scalar_colour}) {
    EXPECT_FALSE(e.empty());
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
}

// habitat-sim's test scenes (BUDVLN_REAL_DATA/habitat-sim/scenes). The
// expected world bounds were worked out apart from this code: each mesh's
// accessor box corners (the meshes are boxes or planes, so the corners are
// vertices) through its node's translation * rotation * scale, then the
// stage rule: simple_room's config says up [0,0,1], front [0,1,0], so
// (x, y, z) -> (x, z, -y); stage_floor1's says Y up and scale 2; plane.glb
// has no config (the bare Z-up rule).
TEST(SceneGltf, HabitatTestScenesLandWhereHabitatPlacesThem) {
  const char* real = std::getenv("BUDVLN_REAL_DATA");
  if (real == nullptr) GTEST_SKIP() << "BUDVLN_REAL_DATA is not set: habitat's scenes not read";
  const fs::path scenes = fs::path(real) / "habitat-sim" / "scenes";
  struct Case {
    const char* file;
    Vec3f min, max;
    size_t triangles_at_least;
  };
  for (const Case& c :
       {Case{
            "simple_room.glb", {-5.2470f, -0.0614f, -5.4486f}, {5.2798f, 2.1535f, 5.3979f}, 7 * 12},
        Case{
            "stage_floor1.glb", {-19.9976f, -1.5862f, -19.9976f}, {19.9976f, 2.1560f, 19.9976f}, 2},
        Case{"plane.glb", {-100, 0, -100}, {100, 0, 100}, 2}}) {
    const Scene s = LoadScene((scenes / c.file).string(), SceneFrame::kHabitat);
    EXPECT_GE(s.triangles.size(), c.triangles_at_least) << c.file;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(s.bounds.min[i], c.min[i], 2e-3) << c.file << " min axis " << i;
      EXPECT_NEAR(s.bounds.max[i], c.max[i], 2e-3) << c.file << " max axis " << i;
    }
  }
  // The .gltf that requires habitat's own MAGNUMX_mesh_views extension.
  try {
    LoadScene((scenes / "batch-multiple-textures.gltf").string(), SceneFrame::kHabitat);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("MAGNUMX_mesh_views"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace budvln::env
