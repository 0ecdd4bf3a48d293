// The .glb half of scene_io.h: geometry and materials through tinygltf.
#include <spdlog/spdlog.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <tuple>
#include <utility>

#include "core/error.h"
#include "core/run_dir.h"
#include "env/scene_frame.h"
#include "env/scene_io.h"
#include "env/scene_pack.h"
#include "env/scene_texture.h"

namespace budvln::env {
namespace {

constexpr const char* kObjectExtra = "budvln_object";
constexpr int kArrayBuffer = 34962;         // GL_ARRAY_BUFFER
constexpr int kElementArrayBuffer = 34963;  // GL_ELEMENT_ARRAY_BUFFER
constexpr double kSrgbMax = 255.0;

// A material colour byte to glTF's linear baseColorFactor and back.
double ByteToLinear(uint8_t c) { return SrgbToLinear(c / kSrgbMax); }
uint8_t LinearToByte(double l) {
  return static_cast<uint8_t>(std::lround(LinearToSrgb(l) * kSrgbMax));
}

std::string WithExtension(const std::string& glb_path, const std::string& ext) {
  std::filesystem::path p(glb_path);
  p.replace_extension(ext);
  return p.string();
}

void AppendBytes(std::vector<unsigned char>* out, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  out->insert(out->end(), p, p + n);
}

// One index at `p`. glTF indices are unsigned bytes, shorts or ints; the caller
// has refused any other component type (a float index would be out of range).
uint32_t ReadIndex(const unsigned char* p, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, sizeof(v));
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, sizeof(v));
      return v;
    }
    default:
      return *p;
  }
}

bool IsIndexType(const tinygltf::Accessor& a) {
  return a.type == TINYGLTF_TYPE_SCALAR &&
         (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT ||
          a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
          a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
}

// The bytes of buffer view `index`, bounds-checked against its buffer (each
// term against what is left, so no sum can wrap around on a crafted offset).
std::span<const unsigned char> ViewBytes(const tinygltf::Model& m, int index,
                                         const std::string& what) {
  if (index < 0 || index >= static_cast<int>(m.bufferViews.size())) {
    Fail("{}: bufferView {} does not exist", what, index);
  }
  const tinygltf::BufferView& view = m.bufferViews[index];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(m.buffers.size())) {
    Fail("{}: bufferView without a valid buffer", what);
  }
  const std::vector<unsigned char>& data = m.buffers[view.buffer].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
    Fail("{}: bufferView reads past the end of its buffer", what);
  }
  return {data.data() + view.byteOffset, view.byteLength};
}

// Pointer to element `i` of an accessor, bounds-checked against its view.
const unsigned char* Element(const tinygltf::Model& m, const tinygltf::Accessor& a, size_t i,
                             const std::string& path) {
  const std::span<const unsigned char> view = ViewBytes(m, a.bufferView, path);
  const int stride = a.ByteStride(m.bufferViews[a.bufferView]);
  if (stride <= 0) Fail("{}: accessor with an invalid stride", path);
  const int element_bytes =
      tinygltf::GetComponentSizeInBytes(a.componentType) * tinygltf::GetNumComponentsInType(a.type);
  if (element_bytes <= 0) Fail("{}: accessor of an unknown component or element type", path);
  const auto element = static_cast<size_t>(element_bytes);
  if (a.byteOffset > view.size() || element > view.size() - a.byteOffset ||
      (i > 0 && (view.size() - a.byteOffset - element) / static_cast<size_t>(stride) < i)) {
    Fail("{}: accessor reads past the end of its buffer", path);
  }
  return view.data() + a.byteOffset + i * static_cast<size_t>(stride);
}

// Appends `bytes` bytes at `data` to buffer 0 as a new buffer view (for
// `target`, 0 for none); its index.
int AddBufferView(tinygltf::Model* model, tinygltf::Buffer* buffer, const void* data, size_t bytes,
                  int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer->data.size();
  AppendBytes(&buffer->data, data, bytes);
  view.byteLength = bytes;
  view.target = target;
  model->bufferViews.push_back(view);
  return static_cast<int>(model->bufferViews.size() - 1);
}

// AddBufferView, and an accessor of `count` elements over it; its index.
int AddAccessor(tinygltf::Model* model, tinygltf::Buffer* buffer, const void* data, size_t bytes,
                int target, int component_type, int type, size_t count) {
  tinygltf::Accessor a;
  a.bufferView = AddBufferView(model, buffer, data, bytes, target);
  a.componentType = component_type;
  a.type = type;
  a.count = count;
  model->accessors.push_back(a);
  return static_cast<int>(model->accessors.size() - 1);
}

// A node transform, column-major as glTF stores it.
using Mat4 = std::array<double, 16>;

Mat4 Identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 Multiply(const Mat4& a, const Mat4& b) {
  Mat4 out{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      double v = 0;
      for (int k = 0; k < 4; ++k) v += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = v;
    }
  }
  return out;
}

double Determinant3(const Mat4& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
         m[8] * (m[1] * m[6] - m[5] * m[2]);
}

Vec3f Apply(const Mat4& m, const Vec3f& p) {
  Vec3f out{};
  for (int r = 0; r < 3; ++r) {
    out[r] = static_cast<float>(m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
  }
  return out;
}

// The columns of the matrix normals transform by: the inverse transpose of
// m's 3x3 part up to a positive factor (its cofactor matrix, with the sign
// of the determinant), so a mirroring node keeps normals pointing out.
std::array<Vec3d, 3> NormalColumns(const Mat4& m) {
  const Vec3d a0{m[0], m[1], m[2]}, a1{m[4], m[5], m[6]}, a2{m[8], m[9], m[10]};
  const auto cross = [](const Vec3d& a, const Vec3d& b) {
    return Vec3d{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const double sign = Determinant3(m) < 0 ? -1.0 : 1.0;
  std::array<Vec3d, 3> cols = {cross(a1, a2), cross(a2, a0), cross(a0, a1)};
  for (Vec3d& c : cols) {
    for (double& x : c) x *= sign;
  }
  return cols;
}

// n transformed by NormalColumns, unit length ((0, 0, 0) stays (0, 0, 0)).
Vec3f TransformNormal(const std::array<Vec3d, 3>& cols, const float* n) {
  Vec3d out{};
  for (int r = 0; r < 3; ++r) out[r] = cols[0][r] * n[0] + cols[1][r] * n[1] + cols[2][r] * n[2];
  const double len = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
  if (!(len > 0) || !std::isfinite(len)) return {0.f, 0.f, 0.f};
  return {static_cast<float>(out[0] / len), static_cast<float>(out[1] / len),
          static_cast<float>(out[2] / len)};
}

// The accessor of attribute `name` of `prim`, or nullptr when it has none.
const tinygltf::Accessor* Attribute(const tinygltf::Model& m, const tinygltf::Primitive& prim,
                                    const char* name, const std::string& path) {
  const auto it = prim.attributes.find(name);
  if (it == prim.attributes.end()) return nullptr;
  if (it->second < 0 || it->second >= static_cast<int>(m.accessors.size())) {
    Fail("{}: {} accessor {} does not exist", path, name, it->second);
  }
  return &m.accessors[it->second];
}

std::string TypeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    default:
      return fmt::format("{}", type);
  }
}

// Checks that accessor `a` of attribute `name` holds `count` elements of one
// of `types`, float or (unless float_only) normalised unsigned byte or short.
void CheckAttribute(const tinygltf::Accessor& a, const char* name, std::initializer_list<int> types,
                    bool float_only, size_t count, const std::string& path) {
  if (std::find(types.begin(), types.end(), a.type) == types.end()) {
    std::string want;
    for (int t : types) want += (want.empty() ? "" : " or ") + TypeName(t);
    Fail("{}: {} accessor has type {}, not {}", path, name, TypeName(a.type), want);
  }
  const int c = a.componentType;
  if (c != TINYGLTF_COMPONENT_TYPE_FLOAT &&
      (float_only || (c != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                      c != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT))) {
    Fail("{}: {} accessor has component type {}, which budvln does not read", path, name, c);
  }
  if (a.count < count) {
    Fail("{}: {} accessor has {} elements for {} positions", path, name, a.count, count);
  }
}

// Element i of an accessor CheckAttribute accepted, as `n` floats
// (normalised integers scaled to [0, 1]).
void ReadFloats(const tinygltf::Model& m, const tinygltf::Accessor& a, size_t i, int n, float* out,
                const std::string& path) {
  const unsigned char* p = Element(m, a, i, path);
  for (int k = 0; k < n; ++k) {
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        out[k] = static_cast<float>(p[k]) / 255.f;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p + 2 * k, sizeof(v));
        out[k] = static_cast<float>(v) / 65535.f;
        break;
      }
      default:
        std::memcpy(out + k, p + 4 * k, sizeof(float));
    }
  }
}

// What a glTF extension that budvln refuses is, for its error line.
std::string ExtensionWhat(const std::string& name) {
  if (name == "KHR_draco_mesh_compression") return " (Draco-compressed geometry)";
  if (name == "EXT_meshopt_compression") return " (meshopt-compressed buffers)";
  if (name == "KHR_texture_basisu") return " (KTX2/Basis Universal textures)";
  if (name == "KHR_mesh_quantization") return " (quantized vertex attributes)";
  return "";
}

// The encoded bytes of glTF image `index`: its bufferView's, bounds-checked,
// or what tinygltf read from its uri (kept by the loader callback).
std::span<const uint8_t> ImageBytes(const tinygltf::Model& m, int index, const std::string& path) {
  const tinygltf::Image& img = m.images[index];
  const std::string what =
      fmt::format("{}: image {} ('{}')", path, index, img.uri.empty() ? img.name : img.uri);
  if (img.bufferView >= 0) return ViewBytes(m, img.bufferView, what);
  if (img.image.empty()) Fail("{}: cannot be read (a missing or empty file)", what);
  return {img.image.data(), img.image.size()};
}

// The node's `matrix`, or translation * rotation * scale.
Mat4 LocalTransform(const tinygltf::Node& n, int index, const std::string& path) {
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16)
      Fail("{}: node {} has a matrix of {} values, not 16", path, index, n.matrix.size());
    Mat4 m;
    std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
    return m;
  }
  if ((!n.translation.empty() && n.translation.size() != 3) ||
      (!n.rotation.empty() && n.rotation.size() != 4) ||
      (!n.scale.empty() && n.scale.size() != 3)) {
    Fail("{}: node {}: translation, rotation and scale need 3, 4 and 3 values", path, index);
  }
  const std::array<double, 3> t =
      n.translation.empty()
          ? std::array<double, 3>{0, 0, 0}
          : std::array<double, 3>{n.translation[0], n.translation[1], n.translation[2]};
  const std::array<double, 3> s = n.scale.empty()
                                      ? std::array<double, 3>{1, 1, 1}
                                      : std::array<double, 3>{n.scale[0], n.scale[1], n.scale[2]};
  double x = 0, y = 0, z = 0, w = 1;  // the rotation quaternion, normalised
  if (!n.rotation.empty()) {
    x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    const double norm = std::sqrt(x * x + y * y + z * z + w * w);
    if (!(norm > 0) || !std::isfinite(norm)) Fail("{}: node {} has a zero rotation", path, index);
    x /= norm, y /= norm, z /= norm, w /= norm;
  }
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                       2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                       2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  Mat4 m{};
  for (int c = 0; c < 3; ++c) {
    for (int row = 0; row < 3; ++row) m[c * 4 + row] = r[row * 3 + c] * s[c];
    m[12 + c] = t[c];
  }
  m[15] = 1;
  return m;
}

}  // namespace

std::string SemanticPathFor(const std::string& glb_path) {
  return WithExtension(glb_path, ".semantic.json");
}
std::string NavMeshPathFor(const std::string& glb_path) {
  return WithExtension(glb_path, ".navmesh");
}

std::string EncodeGlb(const Scene& scene, const std::string& path) {
  const size_t nt = scene.triangles.size();
  if (scene.triangle_material.size() != nt || scene.triangle_object.size() != nt) {
    Fail("{}: scene '{}' has {} triangles but {} materials and {} objects per triangle", path,
         scene.id, nt, scene.triangle_material.size(), scene.triangle_object.size());
  }
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "budvln";
  tinygltf::Buffer buffer;
  // Positions.
  AddAccessor(&model, &buffer, scene.vertices.data(), scene.vertices.size() * sizeof(Vec3f),
              kArrayBuffer, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
              scene.vertices.size());
  tinygltf::Accessor& pos = model.accessors[0];
  // glTF requires the POSITION bounds; computed here, not trusted from scene.bounds.
  Aabb bounds;
  if (!scene.vertices.empty()) bounds.min = bounds.max = scene.vertices[0];
  for (const Vec3f& v : scene.vertices) {
    for (int i = 0; i < 3; ++i) {
      bounds.min[i] = std::min(bounds.min[i], v[i]);
      bounds.max[i] = std::max(bounds.max[i], v[i]);
    }
  }
  pos.minValues = {bounds.min[0], bounds.min[1], bounds.min[2]};
  pos.maxValues = {bounds.max[0], bounds.max[1], bounds.max[2]};
  // Vertex attributes, when the scene has them (foreign or baked scenes;
  // generated ones have none, so their files are unchanged by this).
  std::map<std::string, int> attributes = {{"POSITION", 0}};
  const auto add_attribute = [&](const char* name, const void* data, size_t count, int type,
                                 size_t element) {
    attributes[name] = AddAccessor(&model, &buffer, data, count * element, kArrayBuffer,
                                   TINYGLTF_COMPONENT_TYPE_FLOAT, type, count);
  };
  CheckSurfaces(scene, path);
  if (!scene.normals.empty()) {
    add_attribute("NORMAL", scene.normals.data(), scene.normals.size(), TINYGLTF_TYPE_VEC3,
                  sizeof(Vec3f));
  }
  if (!scene.uvs.empty()) {
    add_attribute("TEXCOORD_0", scene.uvs.data(), scene.uvs.size(), TINYGLTF_TYPE_VEC2,
                  sizeof(scene.uvs[0]));
  }
  if (!scene.colors.empty()) {
    // Held sRGB-encoded; glTF's COLOR_0 is linear.
    std::vector<Vec3f> linear(scene.colors.size());
    for (size_t i = 0; i < linear.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        linear[i][c] = static_cast<float>(SrgbToLinear(scene.colors[i][c]));
      }
    }
    add_attribute("COLOR_0", linear.data(), linear.size(), TINYGLTF_TYPE_VEC3, sizeof(Vec3f));
  }
  // Images: level 0 as an embedded PNG, with its sampler (the factor is
  // baked into the texels already, so the material's factor is 1).
  for (size_t i = 0; i < scene.images.size(); ++i) {
    const TextureImage& image = scene.images[i];
    const std::vector<uint8_t> png =
        EncodePng(image.levels[0], fmt::format("{}: image {} ('{}')", path, i, image.name));
    tinygltf::Image gimage;
    gimage.bufferView = AddBufferView(&model, &buffer, png.data(), png.size(), 0);
    while (buffer.data.size() % 4 != 0) buffer.data.push_back(0);  // keep accessors aligned
    gimage.name = image.name;
    gimage.mimeType = "image/png";
    model.images.push_back(gimage);
    tinygltf::Sampler sampler;
    sampler.wrapS = GlOfWrap(image.wrap_u);
    sampler.wrapT = GlOfWrap(image.wrap_v);
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = static_cast<int>(i);
    texture.sampler = static_cast<int>(i);
    model.textures.push_back(texture);
  }

  for (const Material& mat : scene.materials) {
    tinygltf::Material m;
    m.name = mat.name;
    m.pbrMetallicRoughness.baseColorFactor = {ByteToLinear(mat.rgb[0]), ByteToLinear(mat.rgb[1]),
                                              ByteToLinear(mat.rgb[2]), 1.0};
    if (mat.image >= 0) {
      m.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
      m.pbrMetallicRoughness.baseColorTexture.index = mat.image;
    }
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = 1.0;
    model.materials.push_back(m);
  }

  tinygltf::Mesh mesh;
  mesh.name = scene.id;
  for (size_t begin = 0; begin < nt;) {
    size_t end = begin + 1;
    while (end < nt && scene.triangle_material[end] == scene.triangle_material[begin] &&
           scene.triangle_object[end] == scene.triangle_object[begin]) {
      ++end;
    }
    if (scene.triangle_material[begin] >= scene.materials.size()) {
      Fail("{}: triangle {} has material {} of {}", path, begin, scene.triangle_material[begin],
           scene.materials.size());
    }
    tinygltf::Primitive prim;
    prim.attributes = attributes;
    prim.indices =
        AddAccessor(&model, &buffer, scene.triangles.data() + begin,
                    (end - begin) * sizeof(scene.triangles[0]), kElementArrayBuffer,
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, (end - begin) * 3);
    prim.material = scene.triangle_material[begin];
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Value::Object extras;
    extras[kObjectExtra] = tinygltf::Value(static_cast<int>(scene.triangle_object[begin]));
    prim.extras = tinygltf::Value(std::move(extras));
    mesh.primitives.push_back(std::move(prim));
    begin = end;
  }
  model.buffers.push_back(std::move(buffer));
  model.meshes.push_back(std::move(mesh));
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene gscene;
  gscene.nodes = {0};
  model.scenes.push_back(gscene);
  model.defaultScene = 0;

  std::ostringstream glb;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, glb, /*prettyPrint=*/false, /*writeBinary=*/true)) {
    Fail("{}: tinygltf could not encode the scene", path);
  }
  return std::move(glb).str();
}

void SaveScene(const Scene& scene, const std::string& path) {
  const std::string glb = EncodeGlb(scene, path);
  const std::string semantic_path = SemanticPathFor(path);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << glb;
    if (!out) Fail("{}: cannot write", path);
  }
  std::ofstream side(semantic_path, std::ios::binary | std::ios::trunc);
  side << SemanticsToJson(scene);
  if (!side) Fail("{}: cannot write", semantic_path);
}

namespace {

// The scene of the glTF file `path` (its bytes in `glb` when the caller read
// them: a .glb), placed by `frame`; LoadScene without the scene pack.
// *self_contained (if given) tells whether every buffer and image was in
// the file itself (the GLB binary chunk or a data URI), none another file.
Scene ParseScene(const std::string& path, const StageFrame& frame, const std::string* glb,
                 bool* self_contained = nullptr) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  // Images are decoded by us, after the extension check below: the callback
  // keeps a uri image's bytes (tinygltf read the file); a bufferView image's
  // are read from the buffer, bounds-checked (ImageBytes).
  loader.SetImageLoader(
      [](tinygltf::Image* image, const int, std::string*, std::string*, int, int,
         const unsigned char* bytes, int size, void*) {
        if (image->bufferView < 0 && bytes != nullptr && size > 0) {
          image->image.assign(bytes, bytes + size);
        }
        return true;
      },
      nullptr);
  std::string err, warn;
  const bool text = std::filesystem::path(path).extension() == ".gltf";
  const bool parsed =
      glb != nullptr ? loader.LoadBinaryFromMemory(
                           &model, &err, &warn, reinterpret_cast<const unsigned char*>(glb->data()),
                           static_cast<unsigned int>(glb->size()),
                           std::filesystem::path(path).parent_path().string())
                     : (text ? loader.LoadASCIIFromFile(&model, &err, &warn, path)
                             : loader.LoadBinaryFromFile(&model, &err, &warn, path));
  if (!parsed) {
    std::string line = err.empty() ? (text ? "not a glTF file" : "not a glTF binary") : err;
    std::replace(line.begin(), line.end(), '\n', ' ');
    Fail("{}: {}", path, line);
  }
  // A file that requires an extension may not be read without it (glTF 2.0,
  // extensionsRequired); budvln implements none.
  if (!model.extensionsRequired.empty()) {
    const std::string& ext = model.extensionsRequired.front();
    Fail("{}: requires the glTF extension {}{}, which budvln does not implement", path, ext,
         ExtensionWhat(ext));
  }
  if (self_contained != nullptr) {
    const auto external = [](const std::string& uri) {
      return !uri.empty() && uri.rfind("data:", 0) != 0;
    };
    *self_contained = std::none_of(model.buffers.begin(), model.buffers.end(),
                                   [&](const tinygltf::Buffer& b) { return external(b.uri); }) &&
                      std::none_of(model.images.begin(), model.images.end(),
                                   [&](const tinygltf::Image& i) { return external(i.uri); });
  }
  Scene scene;
  scene.id = std::filesystem::path(path).stem().string();
  // Base-colour images: each glTF image decoded once; one TextureImage per
  // (image, sampler wraps, factor), the factor baked in (scene_texture.h).
  std::map<int, MipLevel> decoded;
  std::map<std::tuple<int, Wrap, Wrap, std::array<double, 3>>, int32_t> made;
  for (const tinygltf::Material& m : model.materials) {
    Material mat;
    mat.name = m.name;
    const auto& f = m.pbrMetallicRoughness.baseColorFactor;
    if (f.size() >= 3) mat.rgb = {LinearToByte(f[0]), LinearToByte(f[1]), LinearToByte(f[2])};
    const int tex = m.pbrMetallicRoughness.baseColorTexture.index;
    if (tex >= 0) {
      if (tex >= static_cast<int>(model.textures.size())) {
        Fail("{}: material '{}' names texture {}, which does not exist", path, m.name, tex);
      }
      const tinygltf::Texture& t = model.textures[tex];
      if (t.source < 0 || t.source >= static_cast<int>(model.images.size())) {
        Fail("{}: texture {} has no image budvln can read (source {})", path, tex, t.source);
      }
      Wrap wrap_u = Wrap::kRepeat, wrap_v = Wrap::kRepeat;
      if (t.sampler >= 0) {
        if (t.sampler >= static_cast<int>(model.samplers.size())) {
          Fail("{}: texture {} names sampler {}, which does not exist", path, tex, t.sampler);
        }
        wrap_u = WrapOfGl(model.samplers[t.sampler].wrapS);
        wrap_v = WrapOfGl(model.samplers[t.sampler].wrapT);
      }
      const std::array<double, 3> factor =
          f.size() >= 3 ? std::array<double, 3>{f[0], f[1], f[2]} : std::array<double, 3>{1, 1, 1};
      const auto key = std::make_tuple(t.source, wrap_u, wrap_v, factor);
      auto found = made.find(key);
      if (found == made.end()) {
        auto level = decoded.find(t.source);
        if (level == decoded.end()) {
          const std::string what = fmt::format("{}: image {}", path, t.source);
          level =
              decoded.emplace(t.source, DecodeImage(ImageBytes(model, t.source, path), what)).first;
        }
        const tinygltf::Image& img = model.images[t.source];
        scene.images.push_back(MakeTexture(level->second, factor, wrap_u, wrap_v,
                                           img.uri.empty() ? img.name : img.uri));
        found = made.emplace(key, static_cast<int32_t>(scene.images.size() - 1)).first;
      }
      mat.image = found->second;
    }
    scene.materials.push_back(mat);
  }
  // The default scene's node tree (the first scene's when none is named;
  // every root node's when the file has no scene), each node's transform
  // applied parent first, a mesh placed once per node that uses it.
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int s =
        model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())
            ? model.defaultScene
            : 0;
    roots = model.scenes[s].nodes;
  } else {
    std::vector<bool> child(model.nodes.size(), false);
    for (const tinygltf::Node& n : model.nodes) {
      for (int c : n.children) {
        if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
      }
    }
    for (size_t i = 0; i < model.nodes.size(); ++i) {
      if (!child[i]) roots.push_back(static_cast<int>(i));
    }
  }
  struct Placed {
    int node;
    Mat4 world;
  };
  std::vector<Placed> placed;  // nodes with a mesh, in depth-first order
  struct Visit {
    int node, depth;
    Mat4 parent;
  };
  std::vector<Visit> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, 0, Identity()});
  while (!stack.empty()) {
    const Visit v = stack.back();
    stack.pop_back();
    if (v.node < 0 || v.node >= static_cast<int>(model.nodes.size())) {
      Fail("{}: node {} does not exist", path, v.node);
    }
    // A valid file is a forest; deeper than its node count means a cycle.
    if (v.depth > static_cast<int>(model.nodes.size())) {
      Fail("{}: the node hierarchy has a cycle (through node {})", path, v.node);
    }
    const tinygltf::Node& n = model.nodes[v.node];
    const Mat4 world = Multiply(v.parent, LocalTransform(n, v.node, path));
    if (n.mesh >= 0) {
      if (n.mesh >= static_cast<int>(model.meshes.size())) {
        Fail("{}: node {} names mesh {}, which does not exist", path, v.node, n.mesh);
      }
      placed.push_back({v.node, world});
    }
    for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) {
      stack.push_back({*c, v.depth + 1, world});
    }
  }
  const auto mode_of = [](const tinygltf::Primitive& prim) {
    return prim.mode == -1 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  };
  const auto is_triangles = [&](const tinygltf::Primitive& prim) {
    const int mode = mode_of(prim);
    return mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
           mode == TINYGLTF_MODE_TRIANGLE_FAN;
  };
  // Which per-vertex attributes the scene carries: those any drawn
  // primitive has (the others' vertices get the neutral value, scene.h).
  bool has_normals = false, has_uvs = false, has_colors = false;
  for (const Placed& at : placed) {
    for (const tinygltf::Primitive& prim : model.meshes[model.nodes[at.node].mesh].primitives) {
      if (!is_triangles(prim)) continue;
      has_normals |= prim.attributes.count("NORMAL") > 0;
      has_uvs |= prim.attributes.count("TEXCOORD_0") > 0;
      has_colors |= prim.attributes.count("COLOR_0") > 0;
    }
  }
  // (node, POSITION, NORMAL, TEXCOORD_0, COLOR_0 accessors) -> first vertex
  std::map<std::array<int, 5>, uint32_t> vertex_base;
  int default_material = -1;
  int skipped = 0;  // primitives that are points or lines, or have no positions
  for (const Placed& at : placed) {
    const bool identity = at.world == Identity();
    // A mirroring transform turns the triangles' winding around: undone here.
    const bool mirrored = Determinant3(at.world) < 0;
    const std::array<Vec3d, 3> normal_columns = NormalColumns(at.world);
    for (const tinygltf::Primitive& prim : model.meshes[model.nodes[at.node].mesh].primitives) {
      const auto it = prim.attributes.find("POSITION");
      if (!is_triangles(prim) || it == prim.attributes.end() || it->second < 0 ||
          it->second >= static_cast<int>(model.accessors.size())) {
        ++skipped;
        continue;
      }
      const int mode = mode_of(prim);
      const tinygltf::Accessor& pa = model.accessors[it->second];
      if (pa.type != TINYGLTF_TYPE_VEC3 || pa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        Fail("{}: POSITION accessor {} is not float VEC3", path, it->second);
      }
      const tinygltf::Accessor* na = Attribute(model, prim, "NORMAL", path);
      const tinygltf::Accessor* ta = Attribute(model, prim, "TEXCOORD_0", path);
      const tinygltf::Accessor* ca = Attribute(model, prim, "COLOR_0", path);
      if (na != nullptr) CheckAttribute(*na, "NORMAL", {TINYGLTF_TYPE_VEC3}, true, pa.count, path);
      if (ta != nullptr)
        CheckAttribute(*ta, "TEXCOORD_0", {TINYGLTF_TYPE_VEC2}, false, pa.count, path);
      if (ca != nullptr) {
        CheckAttribute(*ca, "COLOR_0", {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4}, false, pa.count,
                       path);
      }
      const auto index_of = [&](const char* name) {
        const auto a = prim.attributes.find(name);
        return a == prim.attributes.end() ? -1 : a->second;
      };
      // (No structured binding: clang 14 cannot capture one in the lambda below.)
      const auto inserted = vertex_base.try_emplace(
          {at.node, it->second, index_of("NORMAL"), index_of("TEXCOORD_0"), index_of("COLOR_0")},
          static_cast<uint32_t>(scene.vertices.size()));
      const uint32_t first = inserted.first->second;
      const bool fresh = inserted.second;
      if (fresh) {
        for (size_t i = 0; i < pa.count; ++i) {
          const unsigned char* p = Element(model, pa, i, path);
          Vec3f v;
          std::memcpy(v.data(), p, sizeof(v));
          scene.vertices.push_back(identity ? v : Apply(at.world, v));
          if (has_normals) {
            float n[3] = {0.f, 0.f, 0.f};
            if (na != nullptr) ReadFloats(model, *na, i, 3, n, path);
            scene.normals.push_back(TransformNormal(normal_columns, n));
          }
          if (has_uvs) {
            std::array<float, 2> uv{0.f, 0.f};
            if (ta != nullptr) ReadFloats(model, *ta, i, 2, uv.data(), path);
            for (float& x : uv) x = std::isfinite(x) ? x : 0.f;  // a broken file's NaN or inf
            scene.uvs.push_back(uv);
          }
          if (has_colors) {
            // Linear in the file; stored sRGB-encoded, as base colours are.
            float c[4] = {1.f, 1.f, 1.f, 1.f};
            if (ca != nullptr) ReadFloats(model, *ca, i, 3, c, path);
            scene.colors.push_back({static_cast<float>(LinearToSrgb(c[0])),
                                    static_cast<float>(LinearToSrgb(c[1])),
                                    static_cast<float>(LinearToSrgb(c[2]))});
          }
        }
      }
      std::vector<uint32_t> idx;
      if (prim.indices >= 0) {
        if (prim.indices >= static_cast<int>(model.accessors.size())) {
          Fail("{}: primitive indices accessor {} does not exist", path, prim.indices);
        }
        const tinygltf::Accessor& ia = model.accessors[prim.indices];
        if (!IsIndexType(ia)) {
          Fail("{}: primitive indices accessor {} is not of unsigned scalars", path, prim.indices);
        }
        for (size_t i = 0; i < ia.count; ++i) {
          idx.push_back(ReadIndex(Element(model, ia, i, path), ia.componentType));
        }
      } else {
        for (size_t i = 0; i < pa.count; ++i) idx.push_back(static_cast<uint32_t>(i));
      }
      for (uint32_t i : idx) {
        if (i >= pa.count) Fail("{}: index {} out of range {}", path, i, pa.count);
      }
      int material = prim.material;
      if (material < 0 || material >= static_cast<int>(scene.materials.size())) {
        if (default_material < 0) {
          default_material = static_cast<int>(scene.materials.size());
          scene.materials.push_back(Material{"default", {200, 200, 200}, Texture::kPlain, -1});
        }
        material = default_material;
      }
      int32_t object = -1;
      if (prim.extras.IsObject() && prim.extras.Has(kObjectExtra) &&
          prim.extras.Get(kObjectExtra).IsInt()) {
        object = prim.extras.Get(kObjectExtra).GetNumberAsInt();
      }
      const auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
        if (mirrored) std::swap(b, c);
        scene.triangles.push_back({first + a, first + b, first + c});
        scene.triangle_material.push_back(static_cast<uint16_t>(material));
        scene.triangle_object.push_back(object);
      };
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t t = 0; t + 2 < idx.size(); t += 3) add(idx[t], idx[t + 1], idx[t + 2]);
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // Every other triangle of a strip is wound the other way round.
        for (size_t t = 0; t + 2 < idx.size(); ++t) {
          if (t % 2 == 0) {
            add(idx[t], idx[t + 1], idx[t + 2]);
          } else {
            add(idx[t + 1], idx[t], idx[t + 2]);
          }
        }
      } else {
        for (size_t t = 1; t + 1 < idx.size(); ++t) add(idx[0], idx[t], idx[t + 1]);
      }
    }
  }
  if (skipped > 0) {
    spdlog::info("{}: {} primitive(s) skipped (points, lines or no POSITION)", path, skipped);
  }
  // Images need texture coordinates; without any, materials keep their colour.
  if (scene.uvs.empty() && !scene.images.empty()) {
    spdlog::info("{}: {} image(s) not drawn: no primitive has TEXCOORD_0", path,
                 scene.images.size());
    for (Material& m : scene.materials) m.image = -1;
    scene.images.clear();
  }
  // Into the world frame (scene_frame.h); our own scenes are there already.
  if (!frame.identity()) {
    for (Vec3f& v : scene.vertices) v = frame.ToWorld(v);
    for (Vec3f& n : scene.normals) n = frame.NormalToWorld(n);
  }
  if (!scene.vertices.empty()) {
    scene.bounds.min = scene.bounds.max = scene.vertices[0];
    for (const Vec3f& v : scene.vertices) {
      for (int i = 0; i < 3; ++i) {
        scene.bounds.min[i] = std::min(scene.bounds.min[i], v[i]);
        scene.bounds.max[i] = std::max(scene.bounds.max[i], v[i]);
      }
    }
  }
  const std::string semantic_path = SemanticPathFor(path);
  if (std::filesystem::exists(semantic_path)) {
    std::ifstream in(semantic_path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) Fail("{}: cannot read", semantic_path);
    ApplySemanticsJson(text.str(), semantic_path, &scene);
  }
  return scene;
}

}  // namespace

Scene LoadScene(const std::string& path, SceneFrame rule) {
  if (!std::filesystem::exists(path)) Fail("{}: no such scene file", path);
  const StageFrame frame = StageFrameFor(path, rule);
  // Only a self-contained foreign .glb is packed (scene_pack.h).
  if (std::filesystem::path(path).extension() != ".glb" ||
      std::filesystem::exists(SemanticPathFor(path))) {
    return ParseScene(path, frame, nullptr);
  }
  const std::string glb = ReadFile(path);
  const uint64_t key =
      ScenePackKey({reinterpret_cast<const uint8_t*>(glb.data()), glb.size()}, frame);
  const std::string pack = ScenePackPathFor(path);
  if (std::optional<Scene> packed = ReadScenePack(pack, key)) return std::move(*packed);
  bool self_contained = false;
  Scene scene = ParseScene(path, frame, &glb, &self_contained);
  // A .glb whose images or buffers are other files is never packed: the
  // key covers the .glb's bytes only.
  if (!scene.images.empty() && self_contained) WriteScenePack(scene, key, pack);
  return scene;
}

}  // namespace budvln::env
