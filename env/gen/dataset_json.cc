#include "env/gen/dataset_json.h"

#include <zlib.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace budvln::env::gen {
namespace {

using Json = nlohmann::json;

constexpr int kGzipLevel = 6;

Json Point(const Vec3d& p) { return Json::array({p[0], p[1], p[2]}); }

Json VocabJson(const Vocab& vocab) {
  Json stoi = Json::object();
  for (size_t i = 0; i < vocab.words().size(); ++i) stoi[vocab.words()[i]] = i;
  Json v;
  v["word_list"] = vocab.words();
  v["itos"] = vocab.words();
  v["stoi"] = stoi;
  v["word2idx_dict"] = stoi;
  v["num_vocab"] = vocab.words().size();
  v["PAD_INDEX"] = kPadIndex;
  v["UNK_INDEX"] = kUnkIndex;
  return v;
}

Json EpisodeJson(const Episode& e) {
  Json j;
  j["episode_id"] = e.episode_id;
  j["trajectory_id"] = e.trajectory_id;
  j["scene_id"] = e.scene_id;
  j["start_position"] = Point(e.start_position);
  j["start_rotation"] = Json::array(
      {e.start_rotation[0], e.start_rotation[1], e.start_rotation[2], e.start_rotation[3]});
  j["info"] = {{"geodesic_distance", e.geodesic_distance}};
  j["goals"] = Json::array({{{"position", Point(e.goal_position)}, {"radius", e.goal_radius}}});
  Json ref = Json::array();
  for (const Vec3d& p : e.reference_path) ref.push_back(Point(p));
  j["reference_path"] = ref;
  j["instruction"] = {{"instruction_text", e.instruction_text},
                      {"instruction_tokens", e.instruction_tokens}};
  return j;
}

Json GtJson(const Episode& e) {
  Json loc = Json::array();
  for (const Vec3d& p : e.gt_locations) loc.push_back(Point(p));
  std::vector<int> actions(e.gt_actions.begin(), e.gt_actions.end());
  return {{"actions", actions}, {"forward_steps", e.gt_forward_steps}, {"locations", loc}};
}

}  // namespace

void WriteGzip(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  gzFile f = gzopen(tmp.c_str(), ("wb" + std::to_string(kGzipLevel)).c_str());
  if (f == nullptr) Fail("{}: cannot open for writing", tmp);
  size_t done = 0;
  while (done < text.size()) {
    const unsigned chunk = static_cast<unsigned>(std::min<size_t>(text.size() - done, 1u << 20));
    if (gzwrite(f, text.data() + done, chunk) != static_cast<int>(chunk)) {
      gzclose(f);
      Fail("{}: write failed", tmp);
    }
    done += chunk;
  }
  if (gzclose(f) != Z_OK) Fail("{}: write failed", tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) Fail("{}: cannot rename to {}: {}", tmp, path, ec.message());
}

void WriteSplitFiles(const std::string& dir, const std::string& split,
                     const std::vector<Episode>& episodes, const Vocab& vocab) {
  const std::filesystem::path d = std::filesystem::path(dir) / split;
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  if (ec) Fail("{}: cannot create directory: {}", d.string(), ec.message());
  Json data;
  data["episodes"] = Json::array();
  Json gt = Json::object();
  for (const Episode& e : episodes) {
    data["episodes"].push_back(EpisodeJson(e));
    gt[std::to_string(e.episode_id)] = GtJson(e);
  }
  data["instruction_vocab"] = VocabJson(vocab);
  WriteGzip((d / (split + ".json.gz")).string(), data.dump());
  WriteGzip((d / (split + "_gt.json.gz")).string(), gt.dump());
}

}  // namespace budvln::env::gen
