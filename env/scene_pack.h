// Scene packs: a loaded foreign scene kept on disk as budvln holds it in
// memory (vertices and their attributes in the world frame, triangles,
// materials, decoded images with their mip levels), so a second start of a
// process reads it back instead of parsing the glTF and decoding its JPEGs
// again (a Matterport scan: tens of MB of them).
//
// LoadScene (scene_io.h) writes `<stem>.scenepack` beside a self-contained
// `.glb` that has images (its buffers and images all inside it: a .glb
// naming other files is never packed), and reads it on later loads when its
// key matches: a hash of the .glb's bytes, of the placement in the world
// (scene_frame.h) and of the pack version (bumped with any change to how
// files are decoded). A missing, stale or corrupt pack is not an
// error (the .glb is loaded and the pack rewritten); a pack that cannot be
// written (a read-only folder) is a warning. Our own scenes (with a
// sidecar), and `.gltf` files, whose images are other files, are never
// packed.
//
// Layout (little-endian): "BVSP", version, key, then the scene's fields,
// each array as a count and its elements; every count is checked against
// the file's size before anything is allocated, every index against what
// it indexes, every image's mip chain against the halving rule, before the
// scene is used.
//
// Thread safety: pure functions of their arguments and files.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "env/scene.h"
#include "env/scene_frame.h"

namespace budvln::env {

// "<dir>/<stem>.scenepack" for "<dir>/<stem>.glb".
std::string ScenePackPathFor(const std::string& glb_path);

// The key of a pack made from `glb` (the file's bytes) placed by `frame`.
uint64_t ScenePackKey(std::span<const uint8_t> glb, const StageFrame& frame);

// The pack's bytes, and the scene back from them. DecodeScenePack throws
// Error naming `what` when the bytes are not a well-formed pack of `key`
// (with the reason: magic, version, key, a count or an index).
std::string EncodeScenePack(const Scene& scene, uint64_t key);
Scene DecodeScenePack(std::span<const uint8_t> bytes, uint64_t key, const std::string& what);

// The scene in the pack at `path` when it holds one of `key`; nothing when
// the file is missing, stale or malformed (logged, except a missing file).
std::optional<Scene> ReadScenePack(const std::string& path, uint64_t key);
// Writes the pack atomically; a failure is logged as a warning.
void WriteScenePack(const Scene& scene, uint64_t key, const std::string& path);

}  // namespace budvln::env
