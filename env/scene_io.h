// Scene files: glTF 2.0 (`.glb`, or `.gltf` to read, via tinygltf) for the geometry and
// materials, so a scene we write opens in any glTF viewer, plus a sidecar
// JSON (`<stem>.semantic.json` next to the .glb) for the semantics: scene id,
// exact material colours and textures, objects and rooms.
//
// Layout of a .glb we write: one buffer; one POSITION accessor holding every
// vertex (and NORMAL, TEXCOORD_0 and COLOR_0 accessors when the scene has
// them); one mesh whose primitives are the maximal runs of consecutive
// triangles with the same (material, object), in triangle order, each with
// extras {"budvln_object": instance_id}. Loading our own file therefore gives
// back the scene exactly (same vertices, triangles and order), and saving is
// deterministic, so save(load(save(s))) is byte-identical to save(s).
//
// Foreign .glb files (e.g. Matterport scenes) load as a viewer shows them:
// the default scene's node tree with every node's transform (matrix or TRS,
// parent first; a mesh once per node that uses it), triangle lists, strips
// and fans (points and lines skipped, counted in one log line), then placed
// in the world frame by env.scene_frame's rule (scene_frame.h), with their
// NORMAL (transformed by each node's inverse transpose and the frame's),
// TEXCOORD_0 and COLOR_0 attributes (scene.h). Materials give their
// baseColorFactor and baseColorTexture: each PNG or JPEG image (embedded,
// external or a data URI) is decoded once per scene with the factor baked
// in and its mip levels made (scene_texture.h), with the sampler's wrap
// modes; a texture on another texture coordinate set than 0 is read
// through TEXCOORD_0, and alpha, metallic-roughness, normal and emissive
// maps are not read. A file requiring an extension (Draco, meshopt, KTX2 /
// Basis, ...) is refused with an error naming it. Without a sidecar they
// have no objects or rooms.
//
// Thread safety: the functions are reentrant. Errors: unreadable or malformed
// files throw budvln::Error naming the file and, for the sidecar, the field.
#pragma once

#include <string>

#include "env/scene.h"
#include "env/scene_frame.h"

namespace budvln::env {

// "<dir>/<stem>.semantic.json" for "<dir>/<stem>.glb".
std::string SemanticPathFor(const std::string& glb_path);
// "<dir>/<stem>.navmesh" for "<dir>/<stem>.glb" (NavMesh::LoadOrBuild's cache).
std::string NavMeshPathFor(const std::string& glb_path);

// Writes `path` (.glb) and its sidecar: positions, triangles, materials
// and the semantics; vertex normals, uvs and colours and images (level 0 as
// an embedded PNG, with its sampler; the factor is baked in, so written as
// 1) when the scene has them, as a baked or foreign scene does. A generated
// scene has none, and its file is as before. Throws Error on failure.
void SaveScene(const Scene& scene, const std::string& path);

// The .glb bytes SaveScene writes for `scene` (no sidecar), for a file that
// is to be read as a foreign scene (habitat export). `path` names the file
// in errors. Throws Error.
std::string EncodeGlb(const Scene& scene, const std::string& path);

// Reads `path` and, when it exists, its sidecar, in the world frame by
// `rule` (our own scenes, with a sidecar, are never moved). Throws Error.
Scene LoadScene(const std::string& path, SceneFrame rule = SceneFrame::kHabitat);

// The sidecar alone, as text (used by SaveScene; exposed for tests).
std::string SemanticsToJson(const Scene& scene);
// Applies a sidecar's text to a scene loaded from its .glb (sets id,
// materials, objects, rooms). `file` names the sidecar in errors.
void ApplySemanticsJson(const std::string& text, const std::string& file, Scene* scene);

}  // namespace budvln::env
