// Generating a whole dataset: houses, paths, instructions, splits, files.
//
//   per house, in parallel (oneTBB, GenConfig::threads; every house draws from
//   its own named streams of the seed, so the thread count never matters):
//     GenerateHouse -> SaveScene (.glb + .semantic.json) + navmesh cache
//     PlanPaths per split -> AnalyzePath -> WriteInstruction x instructions_per_path
//   then, in house order, on one thread:
//     episode / trajectory ids -> Vocab
//   then per split, in parallel again: tokens -> {split}/{split}.json.gz and
//     {split}/{split}_gt.json.gz (each file a pure function of its split)
//
// Output directory layout (VLN-CE's, with scenes beside the splits):
//   <out>/scenes/gen/house_007/house_007.glb            geometry (glTF binary)
//   <out>/scenes/gen/house_007/house_007.semantic.json  rooms, objects, materials
//   <out>/scenes/gen/house_007/house_007.navmesh        navmesh cache
//   <out>/{train,val_seen,val_unseen,test}/{split}.json.gz and {split}_gt.json.gz
//   <out>/houses.json                                    which house serves which split
// An episode's scene_id is "gen/house_007/house_007.glb", relative to
// <out>/scenes (set env.scenes_dir to it). Houses are numbered train first,
// then val_unseen, then test; val_seen uses the train houses.
//
// Thread safety: GenerateDataset may be called from one thread at a time per
// output directory; the progress callback is called with a lock held, from
// worker threads.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/records.h"
#include "env/env_config.h"
#include "gen/gen_config.h"
#include "gen/house.h"
#include "gen/instructions.h"
#include "gen/paths.h"

namespace budvln::env::gen {

enum class Split : uint8_t { kTrain = 0, kValSeen = 1, kValUnseen = 2, kTest = 3 };
inline constexpr int kNumSplits = 4;
const std::string& SplitName(Split split);

// One path of a house with its instructions; mention_points[i] holds, for
// instruction i, the point from which each named landmark is seen (in the
// order of instructions[i].mentions).
struct PathDraft {
  PathPlan plan;
  std::vector<Instruction> instructions;
  std::vector<std::vector<Vec3f>> mention_points;
};

struct HouseEpisodes {
  House house;
  std::map<Split, std::vector<PathDraft>> paths;
};

// House `index` of a dataset and `counts[split]` paths for each split, with
// GenConfig::instructions_per_path instructions each. Throws Error.
HouseEpisodes GenerateHouseEpisodes(int index, uint64_t seed, const std::map<Split, int>& counts,
                                    const GenConfig& config, const EnvConfig& env_config,
                                    const NavMeshConfig& nav_config);

struct GenerateOptions {
  PresetSizes sizes;
  uint64_t seed = 1;
  GenConfig gen;
  EnvConfig env;
  NavMeshConfig navmesh;
  std::string out_dir;
};

struct DatasetSummary {
  int houses = 0;
  std::map<Split, int64_t> episodes;
  std::map<Split, int> split_houses;
  int64_t vocab_size = 0;
  int64_t house_attempts = 0;  // layouts drawn; above `houses` when some were rejected
};

// Called as houses finish: (houses done, houses in all).
using Progress = std::function<void(int done, int total)>;

// Generates the dataset into options.out_dir (created; existing files of the
// same names are replaced). Throws Error naming the file or house.
DatasetSummary GenerateDataset(const GenerateOptions& options, const Progress& progress = {});

}  // namespace budvln::env::gen
