// The config keys of the house and episode generator, declared once (see
// docs/design.md): the generation rules under "gen" and the size of every
// preset under "gen.preset.<name>" (quickstart, r2r, tiny), so a preset can be
// resized from the command line: --set gen.preset.quickstart.train_houses=10.
//
// Thread safety: the sections are built once on first use (thread-safe static
// initialisation) and are immutable afterwards; the structs are plain values.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"

namespace budvln::env::gen {

// Rules shared by every preset. Lengths in metres.
struct GenConfig {
  int32_t min_rooms = 4;  // rooms per house, the hallway included
  int32_t max_rooms = 10;
  int32_t max_house_attempts = 20;  // layouts tried before a house is an error
  double min_geodesic_m = 5.0;      // start-to-goal geodesic distance range
  double max_geodesic_m = 20.0;
  double target_geodesic_mean_m = 11.0;  // paths are drawn around this length
  double target_geodesic_sd_m = 3.0;
  int32_t goal_candidates = 40;          // goals tried per path; the closest to the target wins
  double waypoint_spacing_m = 2.5;       // reference path waypoints this far apart
  int32_t instructions_per_path = 3;     // R2R: three
  double rxr_fraction = 0.0;             // share of instructions in the long step-by-step style
  double landmark_max_distance_m = 4.5;  // landmarks farther from the path are not named
  double stop_landmark_max_distance_m = 2.5;  // a stop landmark is this close to the goal
  int32_t threads = 2;                        // oneTBB workers; never changes the output
};

// The size of one dataset preset.
struct PresetSizes {
  int32_t train_houses = 0;
  int32_t train_episodes = 0;
  int32_t val_seen_episodes = 0;  // in train houses, on new paths
  int32_t val_unseen_houses = 0;
  int32_t val_unseen_episodes = 0;
  int32_t test_houses = 0;
  int32_t test_episodes = 0;
};

inline constexpr PresetSizes kQuickstartSizes{30, 600, 99, 6, 100, 6, 100};
inline constexpr PresetSizes kR2rSizes{61, 10819, 778, 11, 1839, 18, 3408};
inline constexpr PresetSizes kTinySizes{3, 30, 6, 2, 12, 1, 6};

// The names of the presets, in the order above.
const std::vector<std::string>& PresetNames();

const config::Section<GenConfig>& GenConfigSection();

// Declares "gen" and every "gen.preset.<name>" section (one contiguous block,
// as the schema requires).
void DeclareGenSections(config::Schema* schema);

// The sizes of preset `name` as configured. Throws Error naming the preset
// when it is unknown.
PresetSizes ReadPreset(const config::Config& config, const std::string& name);

}  // namespace budvln::env::gen
