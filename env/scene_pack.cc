#include "env/scene_pack.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "core/error.h"
#include "core/rng.h"
#include "core/run_dir.h"
#include "env/scene_texture.h"

namespace budvln::env {

namespace {

constexpr uint32_t kMagic = 0x50535642;  // "BVSP" little-endian
// The version of the layout and of what is packed: bump it with any change
// to how LoadScene decodes a file (attributes, images, mip levels, frames),
// so packs made by an older budvln are rebuilt, not reused.
constexpr uint32_t kVersion = 1;

class Writer {
 public:
  template <typename T>
  void Value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <typename T>
  void Array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Value<uint64_t>(v.size());
    if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void String(const std::string& s) {
    Value<uint64_t>(s.size());
    out_.append(s);
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::span<const uint8_t> bytes, const std::string& what) : bytes_(bytes), what_(what) {}

  template <typename T>
  T Value(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    Need(sizeof(T), field);
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> Array(const char* field) {
    const uint64_t n = Value<uint64_t>(field);
    if (n > (bytes_.size() - at_) / sizeof(T)) {
      Fail("{}: {} has {} elements, more than the file holds", what_, field, n);
    }
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), bytes_.data() + at_, n * sizeof(T));  // no null dest
    at_ += n * sizeof(T);
    return v;
  }
  std::string String(const char* field) {
    const std::vector<char> chars = Array<char>(field);
    return std::string(chars.begin(), chars.end());
  }
  bool AtEnd() const { return at_ == bytes_.size(); }
  const std::string& what() const { return what_; }

 private:
  void Need(size_t n, const char* field) {
    if (n > bytes_.size() - at_) Fail("{}: ends inside {}", what_, field);
  }
  std::span<const uint8_t> bytes_;
  size_t at_ = 0;
  const std::string& what_;
};

Wrap ReadWrap(Reader* r, const char* field) {
  const auto w = r->Value<uint8_t>(field);
  if (w > static_cast<uint8_t>(Wrap::kMirror)) Fail("{}: {} is {}", r->what(), field, w);
  return static_cast<Wrap>(w);
}

}  // namespace

std::string ScenePackPathFor(const std::string& glb_path) {
  std::filesystem::path p(glb_path);
  p.replace_extension(".scenepack");
  return p.string();
}

uint64_t ScenePackKey(std::span<const uint8_t> glb, const StageFrame& frame) {
  uint64_t key = MixSeed(
      kVersion, HashName(std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size())));
  for (double v : frame.rotation) key = MixSeed(key, HashName(fmt::format("{:a}", v)));
  for (double v : frame.scale) key = MixSeed(key, HashName(fmt::format("{:a}", v)));
  return key;
}

std::string EncodeScenePack(const Scene& s, uint64_t key) {
  Writer w;
  w.Value(kMagic);
  w.Value(kVersion);
  w.Value(key);
  w.String(s.id);
  w.Array(s.vertices);
  w.Array(s.normals);
  w.Array(s.uvs);
  w.Array(s.colors);
  w.Array(s.triangles);
  w.Array(s.triangle_material);
  w.Array(s.triangle_object);
  w.Value<uint64_t>(s.materials.size());
  for (const Material& m : s.materials) {
    w.String(m.name);
    w.Value(m.rgb);
    w.Value(static_cast<uint8_t>(m.texture));
    w.Value(m.image);
  }
  w.Value<uint64_t>(s.images.size());
  for (const TextureImage& image : s.images) {
    w.String(image.name);
    w.Value(static_cast<uint8_t>(image.wrap_u));
    w.Value(static_cast<uint8_t>(image.wrap_v));
    w.Value<uint64_t>(image.levels.size());
    for (const MipLevel& l : image.levels) {
      w.Value(l.width);
      w.Value(l.height);
      w.Array(l.rgb);
    }
  }
  w.Value(s.bounds);
  return w.Take();
}

Scene DecodeScenePack(std::span<const uint8_t> bytes, uint64_t key, const std::string& what) {
  Reader r(bytes, what);
  if (r.Value<uint32_t>("the magic") != kMagic) Fail("{}: not a budvln scene pack", what);
  const auto version = r.Value<uint32_t>("the version");
  if (version != kVersion) Fail("{}: scene pack version {}, not {}", what, version, kVersion);
  if (r.Value<uint64_t>("the key") != key) Fail("{}: made from another file or placement", what);
  Scene s;
  s.id = r.String("id");
  s.vertices = r.Array<Vec3f>("vertices");
  s.normals = r.Array<Vec3f>("normals");
  s.uvs = r.Array<std::array<float, 2>>("uvs");
  s.colors = r.Array<Vec3f>("colors");
  s.triangles = r.Array<std::array<uint32_t, 3>>("triangles");
  s.triangle_material = r.Array<uint16_t>("triangle_material");
  s.triangle_object = r.Array<int32_t>("triangle_object");
  const size_t nv = s.vertices.size(), nt = s.triangles.size();
  if (s.triangle_material.size() != nt || s.triangle_object.size() != nt) {
    Fail("{}: {} triangles but {} materials and {} objects of them", what, nt,
         s.triangle_material.size(), s.triangle_object.size());
  }
  for (const auto& tri : s.triangles) {
    for (uint32_t v : tri) {
      if (v >= nv) Fail("{}: a triangle names vertex {} of {}", what, v, nv);
    }
  }
  const auto materials = r.Value<uint64_t>("the material count");
  if (materials > bytes.size()) Fail("{}: {} materials, more than the file holds", what, materials);
  for (uint64_t i = 0; i < materials; ++i) {
    Material m;
    m.name = r.String("a material name");
    m.rgb = r.Value<std::array<uint8_t, 3>>("a material colour");
    const auto texture = r.Value<uint8_t>("a material texture");
    if (texture >= kNumTextures) Fail("{}: material {} has texture {}", what, i, texture);
    m.texture = static_cast<Texture>(texture);
    m.image = r.Value<int32_t>("a material image");
    s.materials.push_back(std::move(m));
  }
  for (uint16_t m : s.triangle_material) {
    if (m >= s.materials.size()) Fail("{}: a triangle names material {} of {}", what, m, materials);
  }
  const auto images = r.Value<uint64_t>("the image count");
  if (images > bytes.size()) Fail("{}: {} images, more than the file holds", what, images);
  for (uint64_t i = 0; i < images; ++i) {
    TextureImage image;
    image.name = r.String("an image name");
    image.wrap_u = ReadWrap(&r, "an image's wrap_u");
    image.wrap_v = ReadWrap(&r, "an image's wrap_v");
    const auto levels = r.Value<uint64_t>("an image's level count");
    if (levels == 0 || levels > 32) Fail("{}: image {} has {} levels", what, i, levels);
    for (uint64_t k = 0; k < levels; ++k) {
      MipLevel l;
      l.width = r.Value<int>("a level's width");
      l.height = r.Value<int>("a level's height");
      l.rgb = r.Array<uint8_t>("a level's texels");
      image.levels.push_back(std::move(l));
    }
    s.images.push_back(std::move(image));
  }
  s.bounds = r.Value<Aabb>("the bounds");
  if (!r.AtEnd()) Fail("{}: bytes after the scene", what);
  CheckSurfaces(s, what);
  return s;
}

std::optional<Scene> ReadScenePack(const std::string& path, uint64_t key) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    const std::string bytes = ReadFile(path);
    return DecodeScenePack({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, key,
                           path);
  } catch (const Error& e) {
    spdlog::info("{} (the scene is loaded from its .glb and the pack rewritten)", e.what());
    return std::nullopt;
  }
}

void WriteScenePack(const Scene& scene, uint64_t key, const std::string& path) {
  try {
    WriteFileAtomic(path, EncodeScenePack(scene, key));
  } catch (const Error& e) {
    spdlog::warn("{}: scene pack not written ({})", path, e.what());
  }
}

}  // namespace budvln::env
