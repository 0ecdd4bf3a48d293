#include "gen/gen_config.h"

#include "core/error.h"

namespace budvln::env::gen {
namespace {

enum PresetIndex { kQuickstart = 0, kR2r = 1, kTiny = 2, kNumPresets = 3 };
constexpr PresetSizes kPresetDefaults[kNumPresets] = {kQuickstartSizes, kR2rSizes, kTinySizes};

// One struct type per preset, so each Section gets that preset's defaults
// (a Section takes its defaults from a default-constructed struct).
template <int P>
struct PresetKeys {
  int32_t train_houses = kPresetDefaults[P].train_houses;
  int32_t train_episodes = kPresetDefaults[P].train_episodes;
  int32_t val_seen_episodes = kPresetDefaults[P].val_seen_episodes;
  int32_t val_unseen_houses = kPresetDefaults[P].val_unseen_houses;
  int32_t val_unseen_episodes = kPresetDefaults[P].val_unseen_episodes;
  int32_t test_houses = kPresetDefaults[P].test_houses;
  int32_t test_episodes = kPresetDefaults[P].test_episodes;
};

constexpr double kMaxCount = 1e7;

template <int P>
const config::Section<PresetKeys<P>>& PresetSection() {
  static const auto* section = [] {
    using K = PresetKeys<P>;
    auto* s = new config::Section<K>("gen.preset." + PresetNames()[P]);
    s->Key("train_houses", &K::train_houses, "Houses of the train (and val_seen) split",
           {1, kMaxCount})
        .Key("train_episodes", &K::train_episodes, "Episodes of the train split", {1, kMaxCount})
        .Key("val_seen_episodes", &K::val_seen_episodes,
             "Episodes of val_seen (new paths in train houses)", {0, kMaxCount})
        .Key("val_unseen_houses", &K::val_unseen_houses, "Held-out houses of val_unseen",
             {1, kMaxCount})
        .Key("val_unseen_episodes", &K::val_unseen_episodes, "Episodes of val_unseen",
             {1, kMaxCount})
        .Key("test_houses", &K::test_houses, "Held-out houses of test", {1, kMaxCount})
        .Key("test_episodes", &K::test_episodes, "Episodes of test", {1, kMaxCount});
    return s;
  }();
  return *section;
}

template <int P>
PresetSizes Read(const config::Config& config) {
  const PresetKeys<P> k = PresetSection<P>().Read(config);
  return PresetSizes{k.train_houses,      k.train_episodes,      k.val_seen_episodes,
                     k.val_unseen_houses, k.val_unseen_episodes, k.test_houses,
                     k.test_episodes};
}

}  // namespace

const std::vector<std::string>& PresetNames() {
  static const auto* names = new std::vector<std::string>{"quickstart", "r2r", "tiny"};
  return *names;
}

const config::Section<GenConfig>& GenConfigSection() {
  static const auto* section = [] {
    auto* s = new config::Section<GenConfig>("gen");
    s->Key("min_rooms", &GenConfig::min_rooms, "Fewest rooms of a house, hallway included", {2, 16})
        .Key("max_rooms", &GenConfig::max_rooms, "Most rooms of a house, hallway included", {2, 16})
        .Key("max_house_attempts", &GenConfig::max_house_attempts,
             "Layouts tried per house before generation fails", {1, 1000})
        .Key("min_geodesic_m", &GenConfig::min_geodesic_m,
             "Shortest start-to-goal geodesic distance (m)", {0.5, 100.0})
        .Key("max_geodesic_m", &GenConfig::max_geodesic_m,
             "Longest start-to-goal geodesic distance (m)", {0.5, 100.0})
        .Key("target_geodesic_mean_m", &GenConfig::target_geodesic_mean_m,
             "Path lengths are drawn from a normal law with this mean (m)", {0.5, 100.0})
        .Key("target_geodesic_sd_m", &GenConfig::target_geodesic_sd_m,
             "... and this standard deviation (m)", {0.0, 100.0})
        .Key("goal_candidates", &GenConfig::goal_candidates,
             "Goals tried per path; the one closest to the drawn length wins", {1, 1000})
        .Key("waypoint_spacing_m", &GenConfig::waypoint_spacing_m,
             "Spacing of reference-path waypoints along the geodesic path (m)", {0.25, 20.0})
        .Key("instructions_per_path", &GenConfig::instructions_per_path,
             "Instructions (episodes) per path", {1, 10})
        .Key("rxr_fraction", &GenConfig::rxr_fraction,
             "Share of instructions in the long, step-by-step (RxR-like) style", {0.0, 1.0})
        .Key("landmark_max_distance_m", &GenConfig::landmark_max_distance_m,
             "Landmarks farther than this from the path are never named (m)", {0.5, 50.0})
        .Key("stop_landmark_max_distance_m", &GenConfig::stop_landmark_max_distance_m,
             "A stopping landmark lies within this distance of the goal (m)", {0.1, 10.0})
        .Key("threads", &GenConfig::threads,
             "oneTBB workers for generation (the output never depends on it)", {1, 256});
    return s;
  }();
  return *section;
}

void DeclareGenSections(config::Schema* schema) {
  GenConfigSection().Declare(schema);
  PresetSection<kQuickstart>().Declare(schema);
  PresetSection<kR2r>().Declare(schema);
  PresetSection<kTiny>().Declare(schema);
}

PresetSizes ReadPreset(const config::Config& config, const std::string& name) {
  if (name == PresetNames()[kQuickstart]) return Read<kQuickstart>(config);
  if (name == PresetNames()[kR2r]) return Read<kR2r>(config);
  if (name == PresetNames()[kTiny]) return Read<kTiny>(config);
  Fail("--preset: unknown preset '{}' (known: quickstart, r2r, tiny)", name);
}

}  // namespace budvln::env::gen
