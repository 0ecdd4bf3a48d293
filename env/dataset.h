// Dataset files in the R2R_VLNCE_v1-3 schema (docs/reference.md "Dataset files"),
// field for field:
//
//   <root>/<split>/<split>.json.gz     {"episodes": [...], "instruction_vocab": {...}}
//   <root>/<split>/<split>_gt.json.gz  {"<episode_id>": {"actions", "forward_steps",
//                                                         "locations"}}   (optional)
//
// Episode ids are ints in the files (strings as gt keys); quaternions are
// [x, y, z, w]. Reading validates every field; a malformed file is an Error
// naming the file, the episode and the field, e.g.
//   d/val/val.json.gz: episodes[3] (episode 17): field 'start_position':
//   expected an array of 3 finite numbers (element 1 is NaN or Infinity)
// and nothing is returned (no half-loaded dataset). Writing is deterministic
// (sorted keys, shortest round-trip numbers, mtime-free gzip), so
// write(read(write(d))) is byte-identical to write(d).
//
// Also: the R2R leaderboard prediction file
//   {"<episode_id>": [{"position": [x, y, z], "heading": radians, "stop": bool}, ...]}
// whose first entry is the start state.
//
// Thread safety: free functions, reentrant; a Dataset is a value.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/records.h"
#include "env/vocab.h"

namespace budvln::env {

struct Dataset {
  std::string split;
  std::vector<Episode> episodes;  // in file order
  Vocab vocab;
  bool has_gt = false;  // a _gt file was read (or is to be written)

  // The episode with this id, or nullptr.
  const Episode* Find(int64_t episode_id) const;
};

// "<root>/<split>/<split>.json.gz" and "<root>/<split>/<split>_gt.json.gz".
std::string EpisodesPath(const std::string& root, const std::string& split);
std::string GroundTruthPath(const std::string& root, const std::string& split);

// Reads a split; the _gt file is read when it exists. Throws Error.
Dataset ReadDataset(const std::string& root, const std::string& split);
// Reads explicit files (`gt_path` may be empty: no ground truth).
Dataset ReadDatasetFiles(const std::string& episodes_path, const std::string& gt_path,
                         const std::string& split);
// The split names under `root` (sub-directories holding <name>/<name>.json.gz), sorted.
std::vector<std::string> ListSplits(const std::string& root);
// Where a dataset's scenes are: <root>/scenes when it exists (where `budvln
// generate` puts them), else `scenes_dir` (env.scenes_dir).
std::string ScenesDirOf(const std::string& root, const std::string& scenes_dir);

// Writes a split (creating directories); the _gt file only if has_gt. Throws Error.
void WriteDataset(const Dataset& dataset, const std::string& root);
// Its two halves, which may run concurrently (for one dataset or several):
// {split}/{split}.json.gz, and {split}/{split}_gt.json.gz (nothing without has_gt).
void WriteEpisodesFile(const Dataset& dataset, const std::string& root);
void WriteGroundTruthFile(const Dataset& dataset, const std::string& root);

// The uncompressed JSON texts, as written (for tests and tools).
std::string EpisodesJson(const Dataset& dataset);
std::string GroundTruthJson(const Dataset& dataset);

// One entry of a leaderboard trajectory.
struct PredictionStep {
  Vec3d position{};
  double heading = 0;  // radians; equals the agent's yaw
  bool stop = false;
};
using Predictions = std::map<int64_t, std::vector<PredictionStep>>;

void WritePredictions(const Predictions& predictions, const std::string& path);
Predictions ReadPredictions(const std::string& path);  // throws Error like ReadDataset

}  // namespace budvln::env
