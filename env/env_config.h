// The config keys of env, declared once (docs/design.md "Config keys are
// declared once"): the agent and episode rules under "env", the navmesh build
// parameters under "env.navmesh". Defaults are the VLN-CE / habitat-sim values
// of docs/reference.md "The task"; apps/schema.cc adds both sections to the schema.
//
// Thread safety: the sections are built once on first use (thread-safe static
// initialisation) and immutable afterwards; the structs are plain values.
#pragma once

#include <cstdint>
#include <string>

#include "core/config.h"

namespace budvln::env {

// Agent motion, episode rules and the oracle.
struct EnvConfig {
  double forward_step_m = 0.25;            // MOVE_FORWARD distance
  double turn_deg = 15.0;                  // TURN_LEFT / TURN_RIGHT angle
  int32_t max_steps = 500;                 // actions per episode (STOP included); then failure
  double success_distance_m = 3.0;         // success / oracle success: distance_to_goal < this
  double ndtw_threshold_m = 3.0;           // the d_th of nDTW
  double oracle_stop_radius_m = 0.5;       // the oracle calls STOP within this geodesic distance
  double oracle_waypoint_radius_m = 0.4;   // waypoint mode: switch to the next waypoint within this
  std::string scenes_dir = "data/scenes";  // scene_id of a dataset is relative to this
  std::string scene_frame = "habitat";     // how scene files map to the world (scene_frame.h)
  int32_t max_instruction_tokens = 200;    // instruction_tokens are zero padded to this length
};

// Recast build parameters (habitat-sim defaults). Lengths in metres.
struct NavMeshConfig {
  double cell_size_m = 0.05;
  double cell_height_m = 0.2;
  double agent_height_m = 1.5;
  double agent_radius_m = 0.1;
  double agent_max_climb_m = 0.2;
  double agent_max_slope_deg = 45.0;
  double region_min_size = 20;    // cells (side of the smallest kept region)
  double region_merge_size = 20;  // cells (regions smaller than this are merged)
  double edge_max_len_m = 12.0;
  double edge_max_error = 1.3;  // cells
  int32_t verts_per_poly = 6;
  double detail_sample_dist = 6.0;       // cells
  double detail_sample_max_error = 1.0;  // cell heights
  // Where a scene's navmesh comes from (scene_cache.h): "auto" (habitat-sim's
  // <stem>.navmesh beside the scene when there is one, else built and
  // cached), "habitat" (that file, required) or "build" (always built).
  std::string source = "auto";
};

const config::Section<EnvConfig>& EnvConfigSection();
const config::Section<NavMeshConfig>& NavMeshConfigSection();

}  // namespace budvln::env
