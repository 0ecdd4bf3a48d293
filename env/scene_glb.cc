// The .glb half of scene_io.h: geometry and materials through tinygltf.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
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

Scene LoadScene(const std::string& path) {
  if (!std::filesystem::exists(path)) Fail("{}: no such scene file", path);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&model, &err, &warn, path)) {
    std::string line = err.empty() ? "not a glTF binary" : err;
    std::replace(line.begin(), line.end(), '\n', ' ');
    Fail("{}: {}", path, line);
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
  std::map<int, uint32_t> vertex_base;  // POSITION accessor -> first vertex
  int default_material = -1;
  for (const tinygltf::Mesh& mesh : model.meshes) {
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;
      const auto it = prim.attributes.find("POSITION");
      if (it == prim.attributes.end() || it->second < 0 ||
          it->second >= static_cast<int>(model.accessors.size())) {
        continue;
      }
      const tinygltf::Accessor& pa = model.accessors[it->second];
      if (pa.type != TINYGLTF_TYPE_VEC3 || pa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        Fail("{}: POSITION accessor {} is not float VEC3", path, it->second);
      }
      auto [base, fresh] =
          vertex_base.try_emplace(it->second, static_cast<uint32_t>(scene.vertices.size()));
      if (fresh) {
        for (size_t i = 0; i < pa.count; ++i) {
          const unsigned char* p = Element(model, pa, i, path);
          Vec3f v;
          std::memcpy(v.data(), p, sizeof(v));
          scene.vertices.push_back(v);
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
      for (size_t t = 0; t + 2 < idx.size(); t += 3) {
        std::array<uint32_t, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          if (idx[t + k] >= pa.count)
            Fail("{}: index {} out of range {}", path, idx[t + k], pa.count);
          tri[k] = base->second + idx[t + k];
        }
        scene.triangles.push_back(tri);
        scene.triangle_material.push_back(static_cast<uint16_t>(material));
        scene.triangle_object.push_back(object);
      }
    }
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
