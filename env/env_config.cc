#include "env/env_config.h"

namespace budvln::env {

const config::Section<EnvConfig>& EnvConfigSection() {
  static const auto* section = [] {
    auto* s = new config::Section<EnvConfig>("env");
    s->Key("forward_step_m", &EnvConfig::forward_step_m, "MOVE_FORWARD step length (m)",
           {0.01, 5.0})
        .Key("turn_deg", &EnvConfig::turn_deg, "TURN_LEFT / TURN_RIGHT angle (degrees)",
             {0.1, 180.0})
        .Key("max_steps", &EnvConfig::max_steps,
             "Actions per episode, STOP included; running out is a failure", {1, 100000})
        .Key("success_distance_m", &EnvConfig::success_distance_m,
             "Success and oracle success need distance_to_goal below this (m, strict)",
             {0.0, 100.0})
        .Key("ndtw_threshold_m", &EnvConfig::ndtw_threshold_m,
             "Distance threshold d_th of nDTW (m)", {0.01, 100.0})
        .Key("oracle_stop_radius_m", &EnvConfig::oracle_stop_radius_m,
             "The oracle calls STOP within this geodesic distance of the goal (m)", {0.0, 100.0})
        .Key("oracle_waypoint_radius_m", &EnvConfig::oracle_waypoint_radius_m,
             "Waypoint-following oracle: switch to the next waypoint within this (m)", {0.0, 100.0})
        .Key("scenes_dir", &EnvConfig::scenes_dir,
             "Directory that dataset scene_id paths are relative to")
        .Key("scene_frame", &EnvConfig::scene_frame,
             "How a scene file's coordinates map to the world (Y up): habitat (its stage "
             "config, else a bare .glb is Z up; our own scenes as they are), y_up, z_up",
             {.choices = {"habitat", "y_up", "z_up"}})
        .Key("max_instruction_tokens", &EnvConfig::max_instruction_tokens,
             "instruction_tokens are zero padded (or cut) to this length", {1, 100000});
    return s;
  }();
  return *section;
}

const config::Section<NavMeshConfig>& NavMeshConfigSection() {
  static const auto* section = [] {
    auto* s = new config::Section<NavMeshConfig>("env.navmesh");
    s->Key("cell_size_m", &NavMeshConfig::cell_size_m, "Recast cell size (m)", {0.001, 1.0})
        .Key("cell_height_m", &NavMeshConfig::cell_height_m, "Recast cell height (m)", {0.001, 1.0})
        .Key("agent_height_m", &NavMeshConfig::agent_height_m, "Agent cylinder height (m)",
             {0.01, 10.0})
        .Key("agent_radius_m", &NavMeshConfig::agent_radius_m,
             "Agent cylinder radius; the navmesh is eroded by it (m)", {0.0, 5.0})
        .Key("agent_max_climb_m", &NavMeshConfig::agent_max_climb_m,
             "Highest step the agent climbs (m)", {0.0, 5.0})
        .Key("agent_max_slope_deg", &NavMeshConfig::agent_max_slope_deg,
             "Steepest walkable slope (degrees)", {0.0, 89.0})
        .Key("region_min_size", &NavMeshConfig::region_min_size,
             "Regions smaller than this squared are removed (cells)", {0.0, 1000.0})
        .Key("region_merge_size", &NavMeshConfig::region_merge_size,
             "Regions smaller than this squared are merged (cells)", {0.0, 1000.0})
        .Key("edge_max_len_m", &NavMeshConfig::edge_max_len_m, "Longest polygon edge (m)",
             {0.0, 1000.0})
        .Key("edge_max_error", &NavMeshConfig::edge_max_error,
             "Contour simplification error (cells)", {0.0, 100.0})
        .Key("verts_per_poly", &NavMeshConfig::verts_per_poly, "Vertices per polygon", {3, 6})
        .Key("detail_sample_dist", &NavMeshConfig::detail_sample_dist,
             "Detail mesh sample spacing (cells)", {0.0, 100.0})
        .Key("detail_sample_max_error", &NavMeshConfig::detail_sample_max_error,
             "Detail mesh height error (cell heights)", {0.0, 100.0})
        .Key("source", &NavMeshConfig::source,
             "Where a scene's navmesh comes from: auto (habitat-sim's <stem>.navmesh beside the "
             "scene if there is one, else built and cached), habitat (that file, required), "
             "build (always built; a habitat file is never overwritten)",
             {.choices = {"auto", "habitat", "build"}});
    return s;
  }();
  return *section;
}

}  // namespace budvln::env
