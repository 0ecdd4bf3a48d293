// The .glb half of scene_io.h: geometry and materials through tinygltf.
#include <spdlog/spdlog.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "env/scene_frame.h"
#include "env/scene_io.h"

namespace budvln::env {
namespace {

constexpr const char* kObjectExtra = "budvln_object";
constexpr int kArrayBuffer = 34962;         // GL_ARRAY_BUFFER
constexpr int kElementArrayBuffer = 34963;  // GL_ELEMENT_ARRAY_BUFFER
constexpr double kSrgbMax = 255.0;

// sRGB <-> linear for glTF's baseColorFactor, which is linear.
double SrgbToLinear(uint8_t c) {
  const double s = c / kSrgbMax;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}
uint8_t LinearToSrgb(double l) {
  l = std::clamp(l, 0.0, 1.0);
  const double s = l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
  return static_cast<uint8_t>(std::lround(s * kSrgbMax));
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

// One component at `p` of the given glTF component type, converted to T.
template <typename T>
T ReadComponent(const unsigned char* p, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, sizeof(f));
      return static_cast<T>(f);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, sizeof(v));
      return static_cast<T>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, sizeof(v));
      return static_cast<T>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return static_cast<T>(*p);
    default:
      return T{};
  }
}

// Pointer to element `i` of an accessor, bounds-checked against its buffer.
const unsigned char* Element(const tinygltf::Model& m, const tinygltf::Accessor& a, size_t i,
                             const std::string& path) {
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size())) {
    Fail("{}: accessor without a valid bufferView", path);
  }
  const tinygltf::BufferView& view = m.bufferViews[a.bufferView];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(m.buffers.size())) {
    Fail("{}: bufferView without a valid buffer", path);
  }
  const tinygltf::Buffer& buf = m.buffers[view.buffer];
  const int stride = a.ByteStride(view);
  if (stride <= 0) Fail("{}: accessor with an invalid stride", path);
  const size_t element = static_cast<size_t>(tinygltf::GetComponentSizeInBytes(a.componentType) *
                                             tinygltf::GetNumComponentsInType(a.type));
  const size_t offset = view.byteOffset + a.byteOffset + i * static_cast<size_t>(stride);
  if (offset + element > buf.data.size() || offset + element > view.byteOffset + view.byteLength) {
    Fail("{}: accessor reads past the end of its buffer", path);
  }
  return buf.data.data() + offset;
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

void SaveScene(const Scene& scene, const std::string& path) {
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
  AppendBytes(&buffer.data, scene.vertices.data(), scene.vertices.size() * sizeof(Vec3f));
  tinygltf::BufferView pos_view;
  pos_view.buffer = 0;
  pos_view.byteLength = buffer.data.size();
  pos_view.target = kArrayBuffer;
  model.bufferViews.push_back(pos_view);
  tinygltf::Accessor pos;
  pos.bufferView = 0;
  pos.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  pos.type = TINYGLTF_TYPE_VEC3;
  pos.count = scene.vertices.size();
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
  model.accessors.push_back(pos);

  for (const Material& mat : scene.materials) {
    tinygltf::Material m;
    m.name = mat.name;
    m.pbrMetallicRoughness.baseColorFactor = {SrgbToLinear(mat.rgb[0]), SrgbToLinear(mat.rgb[1]),
                                              SrgbToLinear(mat.rgb[2]), 1.0};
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
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.data.size();
    AppendBytes(&buffer.data, scene.triangles.data() + begin,
                (end - begin) * sizeof(scene.triangles[0]));
    view.byteLength = buffer.data.size() - view.byteOffset;
    view.target = kElementArrayBuffer;
    model.bufferViews.push_back(view);
    tinygltf::Accessor idx;
    idx.bufferView = static_cast<int>(model.bufferViews.size() - 1);
    idx.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    idx.type = TINYGLTF_TYPE_SCALAR;
    idx.count = (end - begin) * 3;
    model.accessors.push_back(idx);
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = 0;
    prim.indices = static_cast<int>(model.accessors.size() - 1);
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
  const std::string semantic_path = SemanticPathFor(path);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << glb.str();
    if (!out) Fail("{}: cannot write", path);
  }
  std::ofstream side(semantic_path, std::ios::binary | std::ios::trunc);
  side << SemanticsToJson(scene);
  if (!side) Fail("{}: cannot write", semantic_path);
}

Scene LoadScene(const std::string& path, SceneFrame rule) {
  if (!std::filesystem::exists(path)) Fail("{}: no such scene file", path);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  // Images are not decoded: materials give base colours only, so far.
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  std::string err, warn;
  const bool text = std::filesystem::path(path).extension() == ".gltf";
  if (!(text ? loader.LoadASCIIFromFile(&model, &err, &warn, path)
             : loader.LoadBinaryFromFile(&model, &err, &warn, path))) {
    std::string line = err.empty() ? (text ? "not a glTF file" : "not a glTF binary") : err;
    std::replace(line.begin(), line.end(), '\n', ' ');
    Fail("{}: {}", path, line);
  }
  // A file that requires an extension may not be read without it (glTF 2.0,
  // extensionsRequired); budvln implements none.
  if (!model.extensionsRequired.empty()) {
    Fail("{}: requires the glTF extension {}, which budvln does not implement", path,
         model.extensionsRequired.front());
  }
  Scene scene;
  scene.id = std::filesystem::path(path).stem().string();
  for (const tinygltf::Material& m : model.materials) {
    Material mat;
    mat.name = m.name;
    const auto& f = m.pbrMetallicRoughness.baseColorFactor;
    if (f.size() >= 3) mat.rgb = {LinearToSrgb(f[0]), LinearToSrgb(f[1]), LinearToSrgb(f[2])};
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
  std::map<std::pair<int, int>, uint32_t> vertex_base;  // (node, POSITION accessor) -> first vertex
  int default_material = -1;
  int skipped = 0;  // primitives that are points or lines, or have no positions
  for (const Placed& at : placed) {
    const bool identity = at.world == Identity();
    // A mirroring transform turns the triangles' winding around: undone here.
    const bool mirrored = Determinant3(at.world) < 0;
    for (const tinygltf::Primitive& prim : model.meshes[model.nodes[at.node].mesh].primitives) {
      const int mode = prim.mode == -1 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      const auto it = prim.attributes.find("POSITION");
      if ((mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
           mode != TINYGLTF_MODE_TRIANGLE_FAN) ||
          it == prim.attributes.end() || it->second < 0 ||
          it->second >= static_cast<int>(model.accessors.size())) {
        ++skipped;
        continue;
      }
      const tinygltf::Accessor& pa = model.accessors[it->second];
      if (pa.type != TINYGLTF_TYPE_VEC3 || pa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        Fail("{}: POSITION accessor {} is not float VEC3", path, it->second);
      }
      // (No structured binding: clang 14 cannot capture one in the lambda below.)
      const auto inserted = vertex_base.try_emplace({at.node, it->second},
                                                    static_cast<uint32_t>(scene.vertices.size()));
      const uint32_t first = inserted.first->second;
      const bool fresh = inserted.second;
      if (fresh) {
        for (size_t i = 0; i < pa.count; ++i) {
          const unsigned char* p = Element(model, pa, i, path);
          Vec3f v;
          std::memcpy(v.data(), p, sizeof(v));
          scene.vertices.push_back(identity ? v : Apply(at.world, v));
        }
      }
      std::vector<uint32_t> idx;
      if (prim.indices >= 0) {
        if (prim.indices >= static_cast<int>(model.accessors.size())) {
          Fail("{}: primitive indices accessor {} does not exist", path, prim.indices);
        }
        const tinygltf::Accessor& ia = model.accessors[prim.indices];
        for (size_t i = 0; i < ia.count; ++i) {
          idx.push_back(ReadComponent<uint32_t>(Element(model, ia, i, path), ia.componentType));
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
          scene.materials.push_back(Material{"default", {200, 200, 200}, Texture::kPlain});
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
  // Into the world frame (scene_frame.h); our own scenes are there already.
  const StageFrame frame = StageFrameFor(path, rule);
  if (!frame.identity()) {
    for (Vec3f& v : scene.vertices) v = frame.ToWorld(v);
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

}  // namespace budvln::env
