// Where a scene file's coordinates land in the world frame (Y up, -Z
// forward, metres: docs/reference.md), by habitat-sim's rules for a stage:
//
// - A stage has an `up` and a `front` direction in its file's coordinates and
//   a `scale`. A mesh point p lands at world  scale * (R p),  where R turns
//   the file's up to world +Y and its front to world -Z (the scale is along
//   world axes, after the rotation, as habitat scales the stage's node above
//   the rotated mesh). habitat does not move a stage by its `origin`, and
//   neither does this.
// - `<stem>.stage_config.json` beside the file sets up, front and scale; a
//   key it leaves out keeps the stage default (up [0,1,0], front [0,0,-1],
//   scale [1,1,1]), or the `stages.default_attributes` of a
//   `*.scene_dataset_config.json` in the file's folder or one of its two
//   parents, which come first. (The dataset's per-stage `configs` entries
//   are not read.)
// - A file with neither is taken as a Matterport mesh (gravity along -Z):
//   up [0,0,1], front [0,1,0], so (x, y, z) lands at (x, z, -y).
//
// `env.scene_frame` picks the rule: `habitat` (the above; our own scenes,
// which have a `.semantic.json` sidecar and are written in the world frame,
// are never moved), `y_up` (every file is in the world frame already) or
// `z_up` (every file is a Z-up mesh, whatever its configs say).
//
// Thread safety: pure functions of the files they read. Errors: a malformed
// config, or up and front that are not orthogonal unit-length directions,
// throw budvln::Error naming the file and the key.
#pragma once

#include <array>
#include <string>

#include "core/records.h"

namespace budvln::env {

enum class SceneFrame { kHabitat, kYUp, kZUp };

// "habitat" | "y_up" | "z_up" (the env.scene_frame values); Error otherwise.
SceneFrame SceneFrameOf(const std::string& name);

// A stage's placement: world = scale * (rotation * p), rotation row-major.
struct StageFrame {
  Vec3d up{0, 1, 0}, front{0, 0, -1}, scale{1, 1, 1};
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::string source;  // what set it: a config file's path, "bare glb (Z up)", "y_up", ...
  bool identity() const;
  Vec3f ToWorld(const Vec3f& p) const;
  // A unit normal n in the file's coordinates, unit in the world's (the
  // inverse transpose of scale * rotation: scale^-1 * rotation * n);
  // (0, 0, 0) stays (0, 0, 0).
  Vec3f NormalToWorld(const Vec3f& n) const;
  // The inverses, from the world to the file's coordinates (writing a scene
  // in this frame): ToFile(ToWorld(p)) == p up to rounding, exactly when the
  // rotation only permutes and negates axes and the scale is 1 (a Z-up
  // stage).
  Vec3f ToFile(const Vec3f& world) const;
  Vec3f NormalToFile(const Vec3f& n) const;
};

// A Matterport-style stage: up [0,0,1], front [0,1,0], so a file point
// (x, y, z) lands at world (x, z, -y), and world (x, y, z) is written at
// (x, -z, y). What a bare .glb is taken to be; `source` names why.
StageFrame ZUpFrame(std::string source);

// The rotation taking `up` to +Y and `front` to -Z (both unit length and
// orthogonal, within 1e-4); Error naming `where` otherwise.
std::array<double, 9> RotationToWorld(const Vec3d& up, const Vec3d& front,
                                      const std::string& where);

// The frame of the scene file `glb_path` under `rule` (see above). Our own
// scenes are recognised by their sidecar and get the identity.
StageFrame StageFrameFor(const std::string& glb_path, SceneFrame rule);

}  // namespace budvln::env
