#include "env/scene_frame.h"

#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/run_dir.h"
#include "env/json_fields.h"
#include "env/scene_io.h"

namespace budvln::env {
namespace {

namespace fs = std::filesystem;
namespace jf = json_fields;

double Dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d Cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// up, front and scale of a stage attributes object, where it sets them.
void ApplyAttributes(const jf::Json& obj, const jf::Where& where, StageFrame* frame) {
  if (!obj.is_object()) {
    Fail("{}: {}expected an object of stage attributes", where.file,
         where.path.empty() ? "" : where.path + ": ");
  }
  if (obj.contains("up")) frame->up = jf::Numbers<3>(obj, "up", where);
  if (obj.contains("front")) frame->front = jf::Numbers<3>(obj, "front", where);
  if (obj.contains("scale")) frame->scale = jf::Numbers<3>(obj, "scale", where);
  for (int i = 0; i < 3; ++i) {
    if (!(frame->scale[i] > 0)) jf::FailAt(where, "scale", "every component must be > 0");
  }
}

// The stage defaults of the nearest *.scene_dataset_config.json in the
// file's folder or its two parents (the first in name order within a folder).
void ApplyDatasetDefaults(const fs::path& glb, StageFrame* frame) {
  fs::path dir = glb.parent_path();
  for (int level = 0; level < 3 && !dir.empty(); ++level, dir = dir.parent_path()) {
    std::error_code ec;
    std::vector<fs::path> configs;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > 27 && name.ends_with(".scene_dataset_config.json")) {
        configs.push_back(e.path());
      }
    }
    if (configs.empty()) {
      if (dir == dir.parent_path()) break;
      continue;
    }
    std::sort(configs.begin(), configs.end());
    const std::string file = configs.front().string();
    const jf::Json json = jf::Parse(ReadFile(configs.front()), file);
    if (json.is_object() && json.contains("stages") && json["stages"].is_object() &&
        json["stages"].contains("default_attributes")) {
      ApplyAttributes(json["stages"]["default_attributes"],
                      jf::Where{file, "stages.default_attributes"}, frame);
    }
    return;
  }
}

}  // namespace

SceneFrame SceneFrameOf(const std::string& name) {
  if (name == "habitat") return SceneFrame::kHabitat;
  if (name == "y_up") return SceneFrame::kYUp;
  if (name == "z_up") return SceneFrame::kZUp;
  Fail("env.scene_frame: '{}' is not one of habitat, y_up, z_up", name);
}

bool StageFrame::identity() const {
  static const std::array<double, 9> kIdentity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  return rotation == kIdentity && scale == Vec3d{1, 1, 1};
}

Vec3f StageFrame::ToWorld(const Vec3f& p) const {
  Vec3f out{};
  for (int r = 0; r < 3; ++r) {
    const double v =
        rotation[3 * r] * p[0] + rotation[3 * r + 1] * p[1] + rotation[3 * r + 2] * p[2];
    out[r] = static_cast<float>(scale[r] * v);
  }
  return out;
}

Vec3f StageFrame::NormalToWorld(const Vec3f& n) const {
  Vec3d out{};
  for (int r = 0; r < 3; ++r) {
    out[r] = (rotation[3 * r] * n[0] + rotation[3 * r + 1] * n[1] + rotation[3 * r + 2] * n[2]) /
             scale[r];
  }
  const double len = std::sqrt(Dot(out, out));
  if (!(len > 0) || !std::isfinite(len)) return {0.f, 0.f, 0.f};
  return {static_cast<float>(out[0] / len), static_cast<float>(out[1] / len),
          static_cast<float>(out[2] / len)};
}

Vec3f StageFrame::ToFile(const Vec3f& world) const {
  // rotation is orthonormal: its inverse is its transpose.
  Vec3f out{};
  for (int c = 0; c < 3; ++c) {
    out[c] = static_cast<float>(rotation[c] * (world[0] / scale[0]) +
                                rotation[3 + c] * (world[1] / scale[1]) +
                                rotation[6 + c] * (world[2] / scale[2]));
  }
  return out;
}

Vec3f StageFrame::NormalToFile(const Vec3f& n) const {
  // The inverse of NormalToWorld: rotation^T * (scale * n), renormalised.
  Vec3d out{};
  for (int c = 0; c < 3; ++c) {
    out[c] = rotation[c] * n[0] * scale[0] + rotation[3 + c] * n[1] * scale[1] +
             rotation[6 + c] * n[2] * scale[2];
  }
  const double len = std::sqrt(Dot(out, out));
  if (!(len > 0) || !std::isfinite(len)) return {0.f, 0.f, 0.f};
  return {static_cast<float>(out[0] / len), static_cast<float>(out[1] / len),
          static_cast<float>(out[2] / len)};
}

StageFrame ZUpFrame(std::string source) {
  StageFrame frame;
  frame.up = {0, 0, 1};
  frame.front = {0, 1, 0};
  frame.source = std::move(source);
  frame.rotation = RotationToWorld(frame.up, frame.front, frame.source);
  return frame;
}

std::array<double, 9> RotationToWorld(const Vec3d& up, const Vec3d& front,
                                      const std::string& where) {
  constexpr double kTolerance = 1e-4;
  if (std::abs(Dot(up, up) - 1) > kTolerance || std::abs(Dot(front, front) - 1) > kTolerance) {
    Fail("{}: 'up' [{}] and 'front' [{}] must be unit vectors", where, fmt::join(up, ", "),
         fmt::join(front, ", "));
  }
  if (std::abs(Dot(up, front)) > kTolerance) {
    Fail("{}: 'up' [{}] and 'front' [{}] must be orthogonal", where, fmt::join(up, ", "),
         fmt::join(front, ", "));
  }
  // The world's axes in the file's coordinates: +Y is up, -Z is front and
  // +X = Y x Z = front x up; the rotation to the world has them as rows.
  const Vec3d x = Cross(front, up);
  return {x[0], x[1], x[2], up[0], up[1], up[2], -front[0], -front[1], -front[2]};
}

StageFrame StageFrameFor(const std::string& glb_path, SceneFrame rule) {
  StageFrame frame;
  const fs::path glb(glb_path);
  if (rule == SceneFrame::kYUp) {
    frame.source = "env.scene_frame y_up";
    return frame;
  }
  if (rule == SceneFrame::kHabitat && fs::exists(SemanticPathFor(glb_path))) {
    frame.source = "a budvln scene (world frame)";
    return frame;
  }
  fs::path config = glb;
  config.replace_extension(".stage_config.json");
  if (rule == SceneFrame::kHabitat && fs::exists(config)) {
    ApplyDatasetDefaults(glb, &frame);
    const std::string file = config.string();
    ApplyAttributes(jf::Parse(ReadFile(config), file), jf::Where{file, ""}, &frame);
    frame.source = file;
    frame.rotation = RotationToWorld(frame.up, frame.front, frame.source);
    return frame;
  }
  return ZUpFrame(rule == SceneFrame::kZUp ? "env.scene_frame z_up" : "a bare .glb (Z up)");
}

}  // namespace budvln::env
