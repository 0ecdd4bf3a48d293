#include "env/dataset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "env/ground_truth.h"
#include "env/gzip.h"
#include "env/sample_scenes.h"
#include "sample_dataset.h"
#include "testing.h"

namespace budvln::env {
namespace {

std::string ReadBytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

using testing_data::MakeSampleDataset;
Dataset MakeDataset() { return MakeSampleDataset(); }

TEST(Vocab, TokenizesLikeHabitatAndPadsWithZero) {
  EXPECT_EQ(Tokenize("Walk past the red table, then turn left."),
            (std::vector<std::string>{"walk", "past", "the", "red", "table", "then", "turn", "left",
                                      "."}));
  EXPECT_EQ(Tokenize("the kitchen's door?"),
            (std::vector<std::string>{"the", "kitchen", "'", "s", "door"}));
  EXPECT_EQ(Tokenize("  half-way  "), (std::vector<std::string>{"half-way"}));
  const Vocab v = Vocab::FromTexts({"go left", "go right"});
  EXPECT_EQ(v.words(), (std::vector<std::string>{"<PAD>", "<UNK>", "go", "left", "right"}));
  EXPECT_EQ(v.Encode("Go up left", 5), (std::vector<int32_t>{2, kUnkIndex, 3, kPadIndex, 0}));
  EXPECT_EQ(v.Encode("go go go", 2), (std::vector<int32_t>{2, 2}));
  EXPECT_THROW(Vocab({"only"}), Error);
}

TEST(Dataset, RoundTripIsExactAndByteStable) {
  testing::TempDir dir;
  const Dataset d = MakeDataset();
  WriteDataset(d, dir.path().string());
  const std::string ep_path = EpisodesPath(dir.path().string(), "val_seen");
  const std::string gt_path = GroundTruthPath(dir.path().string(), "val_seen");
  ASSERT_TRUE(std::filesystem::exists(ep_path));
  ASSERT_TRUE(std::filesystem::exists(gt_path));
  EXPECT_EQ(ListSplits(dir.path().string()), std::vector<std::string>{"val_seen"});
  const Dataset r = ReadDataset(dir.path().string(), "val_seen");
  ASSERT_EQ(r.episodes.size(), d.episodes.size());
  EXPECT_TRUE(r.has_gt);
  EXPECT_EQ(r.vocab.words(), d.vocab.words());
  for (size_t i = 0; i < d.episodes.size(); ++i) {
    const Episode& a = d.episodes[i];
    const Episode& b = r.episodes[i];
    EXPECT_EQ(a.episode_id, b.episode_id);
    EXPECT_EQ(a.trajectory_id, b.trajectory_id);
    EXPECT_EQ(a.scene_id, b.scene_id);
    EXPECT_EQ(a.start_position, b.start_position);
    EXPECT_EQ(a.start_rotation, b.start_rotation);
    EXPECT_EQ(a.goal_position, b.goal_position);
    EXPECT_EQ(a.goal_radius, b.goal_radius);
    EXPECT_EQ(a.geodesic_distance, b.geodesic_distance);
    EXPECT_EQ(a.reference_path, b.reference_path);
    EXPECT_EQ(a.instruction_text, b.instruction_text);
    EXPECT_EQ(a.instruction_tokens, b.instruction_tokens);
    EXPECT_EQ(a.gt_actions, b.gt_actions);
    EXPECT_EQ(a.gt_locations, b.gt_locations);
    EXPECT_EQ(a.gt_forward_steps, b.gt_forward_steps);
  }
  testing::TempDir again;
  WriteDataset(r, again.path().string());
  EXPECT_EQ(ReadBytes(ep_path), ReadBytes(EpisodesPath(again.path().string(), "val_seen")));
  EXPECT_EQ(ReadBytes(gt_path), ReadBytes(GroundTruthPath(again.path().string(), "val_seen")));
  // The schema, field for field: ids are ints, the vocab has every key.
  const std::string text = ReadGzipFile(ep_path);
  for (const char* key :
       {"\"episode_id\":100", "\"trajectory_id\":7", "\"goals\":[{", "\"radius\":3.0",
        "\"info\":{\"geodesic_distance\":", "\"instruction_tokens\":[",
        "\"word_list\":[\"<PAD>\",\"<UNK>\"", "\"PAD_INDEX\":0", "\"UNK_INDEX\":1",
        "\"num_vocab\":", "\"itos\":", "\"stoi\":", "\"word2idx_dict\":"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  EXPECT_NE(ReadGzipFile(gt_path).find("\"100\":{\"actions\":["), std::string::npos);
}

TEST(Dataset, GroundTruthReplaysInOurEnv) {
  const Dataset d = MakeDataset();
  Env env(NavMesh::Build(RoomGrid(2, 5, 4), NavMeshConfig{}), EnvConfig{});
  for (const Episode& e : d.episodes) {
    EXPECT_EQ(e.gt_locations.size(), static_cast<size_t>(e.gt_forward_steps) + 1);
    const ReplayReport r = ReplayGroundTruth(&env, e, 1e-6);
    EXPECT_TRUE(r.ok) << r.problem;
    EXPECT_EQ(r.max_deviation_m, 0);
    EXPECT_EQ(env.Metrics().success, 1);
  }
  Episode bad = d.episodes[0];
  bad.gt_locations.back()[0] += 1.0;
  EXPECT_FALSE(ReplayGroundTruth(&env, bad, 0.01).ok);
}

// Writes the episodes file of `d` with `from` replaced by `to` in its JSON.
std::string WriteCorrupted(const testing::TempDir& dir, const Dataset& d, const std::string& from,
                           const std::string& to) {
  std::string text = EpisodesJson(d);
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const std::string path = (dir / "bad.json.gz").string();
  WriteGzipFile(path, text);
  return path;
}

void ExpectRejected(const std::string& path, const std::vector<std::string>& parts) {
  try {
    ReadDatasetFiles(path, "", "val_seen");
    ADD_FAILURE() << "expected an Error for " << path;
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
  }
}

TEST(Dataset, MalformedFilesNameTheFileEpisodeAndField) {
  testing::TempDir dir;
  const Dataset d = MakeDataset();
  const std::string scene = "\"scene_id\":\"sample/grid/grid.glb\",";
  // Missing field (in the first episode, id 100).
  ExpectRejected(WriteCorrupted(dir, d, scene, ""),
                 {"bad.json.gz", "episodes[0]", "episode 100", "scene_id", "missing"});
  // Wrong type.
  ExpectRejected(WriteCorrupted(dir, d, "\"trajectory_id\":7}", "\"trajectory_id\":\"7\"}"),
                 {"episode 100", "trajectory_id", "integer"});
  // NaN as Python's json module writes it.
  const std::string start = "\"start_position\":[";
  ExpectRejected(WriteCorrupted(dir, d, start, start + "NaN,"),
                 {"episode 100", "start_position", "NaN"});
  // Not gzip, not JSON.
  const std::string junk = (dir / "junk.json.gz").string();
  testing::WriteText(junk, "plain text");
  ExpectRejected(junk, {"junk.json.gz", "gzip"});
  WriteGzipFile(junk, "{\"episodes\": [");
  ExpectRejected(junk, {"junk.json.gz", "invalid JSON"});
  WriteGzipFile(junk, "{\"episodes\": [1e999]}");  // out of range for a double
  ExpectRejected(junk, {"junk.json.gz", "invalid JSON"});
  // Ground truth that does not match forward_steps.
  WriteDataset(d, dir.path().string());
  std::string gt = GroundTruthJson(d);
  const std::string fs = "\"forward_steps\":" + std::to_string(d.episodes[0].gt_forward_steps);
  gt.replace(gt.find(fs), fs.size(), "\"forward_steps\":1");
  WriteGzipFile(GroundTruthPath(dir.path().string(), "val_seen"), gt);
  try {
    ReadDataset(dir.path().string(), "val_seen");
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode 100"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("locations"), std::string::npos) << e.what();
  }
}

TEST(Dataset, PredictionFileRoundTrips) {
  testing::TempDir dir;
  Predictions p;
  p[3] = {{{1, 0.2, 2}, 0.5, false}, {{1.25, 0.2, 2}, 0.5, true}};
  p[10] = {{{0, 0, 0}, -3.0, true}};
  const std::string path = (dir / "preds.json").string();
  WritePredictions(p, path);
  const Predictions r = ReadPredictions(path);
  ASSERT_EQ(r.size(), 2u);
  ASSERT_EQ(r.at(3).size(), 2u);
  EXPECT_EQ(r.at(3)[1].position, (Vec3d{1.25, 0.2, 2}));
  EXPECT_TRUE(r.at(3)[1].stop);
  EXPECT_EQ(r.at(10)[0].heading, -3.0);
  testing::WriteText(path, "{\"3\": [{\"position\": [1, 2], \"heading\": 0, \"stop\": true}]}");
  EXPECT_THROW(ReadPredictions(path), Error);
}

}  // namespace
}  // namespace budvln::env
