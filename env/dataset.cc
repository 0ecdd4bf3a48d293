#include "env/dataset.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "core/error.h"
#include "env/gzip.h"
#include "env/json_fields.h"

namespace budvln::env {
namespace {

using json_fields::Json;
using json_fields::Where;
namespace jf = json_fields;

constexpr int kMaxAction = 3;  // TURN_RIGHT

Json Vec(const Vec3d& v) { return Json::array({v[0], v[1], v[2]}); }

std::vector<Vec3d> Points(const Json& obj, const char* key, const Where& w) {
  const Json& a = jf::Array(obj, key, w);
  std::vector<Vec3d> out;
  out.reserve(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    out.push_back(jf::NumbersAt<3>(a[i], w, std::string(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Episode ParseEpisode(const Json& e, const Where& w0) {
  Where w{w0.file, w0.path};
  Episode ep;
  ep.episode_id = jf::Int(e, "episode_id", w);
  w.path += " (episode " + std::to_string(ep.episode_id) + ")";
  ep.trajectory_id = jf::Int(e, "trajectory_id", w);
  ep.scene_id = jf::String(e, "scene_id", w);
  ep.start_position = jf::Numbers<3>(e, "start_position", w);
  ep.start_rotation = jf::Numbers<4>(e, "start_rotation", w);
  ep.geodesic_distance = jf::Number(jf::Field(e, "info", w), "geodesic_distance", w.Sub("info"));
  const Json& goals = jf::Array(e, "goals", w);
  if (goals.empty()) jf::FailAt(w, "goals", "expected at least one goal");
  const Where gw = w.Sub("goals[0]");
  ep.goal_position = jf::Numbers<3>(goals[0], "position", gw);
  ep.goal_radius = jf::Number(goals[0], "radius", gw);
  ep.reference_path = Points(e, "reference_path", w);
  if (ep.reference_path.empty()) jf::FailAt(w, "reference_path", "is empty");
  const Json& instr = jf::Field(e, "instruction", w);
  const Where iw = w.Sub("instruction");
  ep.instruction_text = jf::String(instr, "instruction_text", iw);
  const Json& tokens = jf::Array(instr, "instruction_tokens", iw);
  ep.instruction_tokens.reserve(tokens.size());
  for (const Json& t : tokens) {
    if (!t.is_number_integer()) jf::FailAt(iw, "instruction_tokens", "expected integers");
    ep.instruction_tokens.push_back(t.get<int32_t>());
  }
  return ep;
}

Json EpisodeToJson(const Episode& ep) {
  Json e;
  e["episode_id"] = ep.episode_id;
  e["trajectory_id"] = ep.trajectory_id;
  e["scene_id"] = ep.scene_id;
  e["start_position"] = Vec(ep.start_position);
  e["start_rotation"] = Json::array(
      {ep.start_rotation[0], ep.start_rotation[1], ep.start_rotation[2], ep.start_rotation[3]});
  e["info"] = {{"geodesic_distance", ep.geodesic_distance}};
  e["goals"] = Json::array({{{"position", Vec(ep.goal_position)}, {"radius", ep.goal_radius}}});
  Json path = Json::array();
  for (const Vec3d& p : ep.reference_path) path.push_back(Vec(p));
  e["reference_path"] = std::move(path);
  e["instruction"] = {{"instruction_text", ep.instruction_text},
                      {"instruction_tokens", ep.instruction_tokens}};
  return e;
}

std::string ReadPlain(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail("{}: cannot open", path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void ParseGroundTruth(const Json& gt, const std::string& file, Dataset* d) {
  if (!gt.is_object()) Fail("{}: expected an object keyed by episode id", file);
  std::map<int64_t, size_t> index;
  for (size_t i = 0; i < d->episodes.size(); ++i) index[d->episodes[i].episode_id] = i;
  for (const auto& [key, value] : gt.items()) {
    int64_t id = 0;
    size_t used = 0;
    try {
      id = std::stoll(key, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != key.size() || key.empty()) Fail("{}: key '{}' is not an episode id", file, key);
    const auto it = index.find(id);
    if (it == index.end()) Fail("{}: episode {}: not in the episodes file", file, id);
    const Where w{file, "episode " + key};
    Episode& ep = d->episodes[it->second];
    const Json& actions = jf::Array(value, "actions", w);
    ep.gt_actions.clear();
    for (const Json& a : actions) {
      if (!a.is_number_integer() || a.get<int64_t>() < 0 || a.get<int64_t>() > kMaxAction) {
        jf::FailAt(w, "actions", "expected integers in [0, 3]");
      }
      ep.gt_actions.push_back(static_cast<uint8_t>(a.get<int64_t>()));
    }
    if (ep.gt_actions.empty() || ep.gt_actions.back() != 0) {
      jf::FailAt(w, "actions", "must end in STOP (0)");
    }
    ep.gt_forward_steps = static_cast<int32_t>(jf::Int(value, "forward_steps", w));
    ep.gt_locations = Points(value, "locations", w);
    if (static_cast<int64_t>(ep.gt_locations.size()) != ep.gt_forward_steps + 1) {
      jf::FailAt(
          w, "locations",
          "has " + std::to_string(ep.gt_locations.size()) +
              " entries, expected forward_steps + 1 = " + std::to_string(ep.gt_forward_steps + 1));
    }
  }
  d->has_gt = true;
}

}  // namespace

const Episode* Dataset::Find(int64_t episode_id) const {
  for (const Episode& e : episodes) {
    if (e.episode_id == episode_id) return &e;
  }
  return nullptr;
}

std::string EpisodesPath(const std::string& root, const std::string& split) {
  return (std::filesystem::path(root) / split / (split + ".json.gz")).string();
}
std::string GroundTruthPath(const std::string& root, const std::string& split) {
  return (std::filesystem::path(root) / split / (split + "_gt.json.gz")).string();
}

Dataset ReadDataset(const std::string& root, const std::string& split) {
  const std::string gt = GroundTruthPath(root, split);
  return ReadDatasetFiles(EpisodesPath(root, split), std::filesystem::exists(gt) ? gt : "", split);
}

Dataset ReadDatasetFiles(const std::string& episodes_path, const std::string& gt_path,
                         const std::string& split) {
  if (!std::filesystem::exists(episodes_path)) Fail("{}: no such dataset file", episodes_path);
  const Json j = jf::Parse(ReadGzipFile(episodes_path), episodes_path);
  const Where top{episodes_path, ""};
  Dataset d;
  d.split = split;
  const Json& vocab = jf::Field(j, "instruction_vocab", top);
  const Json& words = jf::Array(vocab, "word_list", top.Sub("instruction_vocab"));
  std::vector<std::string> list;
  for (const Json& w : words) {
    if (!w.is_string()) jf::FailAt(top.Sub("instruction_vocab"), "word_list", "expected strings");
    list.push_back(w.get<std::string>());
  }
  try {
    d.vocab = Vocab(std::move(list));
  } catch (const Error& e) {
    Fail("{}: instruction_vocab: {}", episodes_path, e.what());
  }
  const Json& episodes = jf::Array(j, "episodes", top);
  std::set<int64_t> ids;
  d.episodes.reserve(episodes.size());
  for (size_t i = 0; i < episodes.size(); ++i) {
    Episode ep =
        ParseEpisode(episodes[i], Where{episodes_path, "episodes[" + std::to_string(i) + "]"});
    if (!ids.insert(ep.episode_id).second) {
      Fail("{}: episodes[{}]: episode_id {} appears twice", episodes_path, i, ep.episode_id);
    }
    d.episodes.push_back(std::move(ep));
  }
  if (!gt_path.empty()) ParseGroundTruth(jf::Parse(ReadGzipFile(gt_path), gt_path), gt_path, &d);
  return d;
}

std::string ScenesDirOf(const std::string& root, const std::string& scenes_dir) {
  const auto local = std::filesystem::path(root) / "scenes";
  if (!root.empty() && std::filesystem::is_directory(local)) return local.string();
  return scenes_dir;
}

std::vector<std::string> ListSplits(const std::string& root) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(root, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && std::filesystem::exists(EpisodesPath(root, name))) {
      out.push_back(name);
    }
  }
  if (ec) Fail("{}: cannot list ({})", root, ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

std::string EpisodesJson(const Dataset& d) {
  Json j;
  Json episodes = Json::array();
  for (const Episode& ep : d.episodes) episodes.push_back(EpisodeToJson(ep));
  j["episodes"] = std::move(episodes);
  const auto& words = d.vocab.words();
  Json stoi = Json::object();
  for (size_t i = 0; i < words.size(); ++i) stoi[words[i]] = i;
  j["instruction_vocab"] = {{"word_list", words},        {"itos", words},
                            {"word2idx_dict", stoi},     {"stoi", stoi},
                            {"num_vocab", words.size()}, {"PAD_INDEX", kPadIndex},
                            {"UNK_INDEX", kUnkIndex}};
  return j.dump();
}

std::string GroundTruthJson(const Dataset& d) {
  Json j = Json::object();
  for (const Episode& ep : d.episodes) {
    Json locations = Json::array();
    for (const Vec3d& p : ep.gt_locations) locations.push_back(Vec(p));
    std::vector<int> actions(ep.gt_actions.begin(), ep.gt_actions.end());
    j[std::to_string(ep.episode_id)] = {{"actions", actions},
                                        {"forward_steps", ep.gt_forward_steps},
                                        {"locations", std::move(locations)}};
  }
  return j.dump();
}

namespace {

void CreateParent(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  if (ec) Fail("{}: cannot create the directory ({})", path, ec.message());
}

}  // namespace

void WriteEpisodesFile(const Dataset& d, const std::string& root) {
  const std::string path = EpisodesPath(root, d.split);
  CreateParent(path);
  WriteGzipFile(path, EpisodesJson(d));
}

void WriteGroundTruthFile(const Dataset& d, const std::string& root) {
  if (!d.has_gt) return;
  const std::string path = GroundTruthPath(root, d.split);
  CreateParent(path);
  WriteGzipFile(path, GroundTruthJson(d));
}

void WriteDataset(const Dataset& d, const std::string& root) {
  WriteEpisodesFile(d, root);
  WriteGroundTruthFile(d, root);
}

void WritePredictions(const Predictions& predictions, const std::string& path) {
  Json j = Json::object();
  for (const auto& [id, steps] : predictions) {
    Json list = Json::array();
    for (const PredictionStep& s : steps) {
      list.push_back({{"position", Vec(s.position)}, {"heading", s.heading}, {"stop", s.stop}});
    }
    j[std::to_string(id)] = std::move(list);
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << j.dump();
  out.close();
  if (!out) Fail("{}: cannot write", path);
}

Predictions ReadPredictions(const std::string& path) {
  const Json j = jf::Parse(ReadPlain(path), path);
  if (!j.is_object()) Fail("{}: expected an object keyed by episode id", path);
  Predictions out;
  for (const auto& [key, value] : j.items()) {
    size_t used = 0;
    int64_t id = 0;
    try {
      id = std::stoll(key, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != key.size() || key.empty()) Fail("{}: key '{}' is not an episode id", path, key);
    if (!value.is_array()) Fail("{}: episode {}: expected a list of steps", path, key);
    auto& steps = out[id];
    for (size_t i = 0; i < value.size(); ++i) {
      const Where w{path, "episode " + key + " step " + std::to_string(i)};
      steps.push_back({jf::Numbers<3>(value[i], "position", w), jf::Number(value[i], "heading", w),
                       jf::Bool(value[i], "stop", w)});
    }
  }
  return out;
}

}  // namespace budvln::env
