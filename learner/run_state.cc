#include "learner/run_state.h"

#include <algorithm>

#include "core/error.h"
#include "core/run_dir.h"
#include "transport/reject.h"

namespace budvln::learner {

namespace fs = std::filesystem;

namespace {

template <typename T>
T Get(const nlohmann::json& j, const char* key, const std::string& source) {
  auto it = j.find(key);
  if (it == j.end()) Fail("{}: missing key '{}'", source, key);
  try {
    return it->get<T>();
  } catch (const nlohmann::json::exception&) {
    Fail("{}: key '{}' has the wrong type", source, key);
  }
}

std::string Numbered(const char* stem, uint64_t sequence, const char* ext) {
  return std::string(stem) + "-" + std::to_string(sequence) + ext;
}

}  // namespace

bool RunState::Finished(const std::string& stage) const {
  return std::find(finished.begin(), finished.end(), stage) != finished.end();
}

nlohmann::json MeanMetricsJson(const env::MeanMetrics& m) {
  return {{"episodes", m.episodes},
          {"ne", m.distance_to_goal},
          {"os", m.oracle_success},
          {"sr", m.success},
          {"spl", m.spl},
          {"ndtw", m.ndtw},
          {"sdtw", m.sdtw},
          {"path_length", m.path_length},
          {"oracle_ne", m.oracle_navigation_error},
          {"steps", m.steps_taken}};
}

env::MeanMetrics MeanMetricsFromJson(const nlohmann::json& j, const std::string& source) {
  env::MeanMetrics m;
  m.episodes = Get<int64_t>(j, "episodes", source);
  m.distance_to_goal = Get<double>(j, "ne", source);
  m.oracle_success = Get<double>(j, "os", source);
  m.success = Get<double>(j, "sr", source);
  m.spl = Get<double>(j, "spl", source);
  m.ndtw = Get<double>(j, "ndtw", source);
  m.sdtw = Get<double>(j, "sdtw", source);
  m.path_length = Get<double>(j, "path_length", source);
  m.oracle_navigation_error = Get<double>(j, "oracle_ne", source);
  m.steps_taken = Get<double>(j, "steps", source);
  return m;
}

nlohmann::json RejectedJson(const std::array<uint64_t, kNumRejectReasons>& counts) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < kNumRejectReasons; ++i) {
    j[transport::RejectReasonName(static_cast<transport::RejectReason>(i))] = counts[i];
  }
  return j;
}

nlohmann::json ActorTotalsJson(const Status& t) {
  nlohmann::json ends = nlohmann::json::object();
  for (int i = 0; i < kNumEndReasons; ++i) {
    ends[EndReasonName(static_cast<EndReason>(i))] = t.probe_ends[i];
  }
  return {{"env_steps", t.env_steps},
          {"oracle_steps", t.oracle_steps},
          {"episodes", t.episodes},
          {"rollouts", t.rollouts},
          {"groups", t.groups},
          {"rectifications", t.rectifications},
          {"probe_ends", ends},
          {"rejected_samples", RejectedJson(t.rejected_samples)},
          {"weights_skipped", t.weights_skipped},
          {"seconds",
           {{"render", t.seconds_render},
            {"env", t.seconds_env},
            {"inference", t.seconds_inference},
            {"transport", t.seconds_transport},
            {"wall", t.wall_seconds}}}};
}

Status ActorTotalsFromJson(const nlohmann::json& j, const std::string& source) {
  Status t;
  t.env_steps = Get<uint64_t>(j, "env_steps", source);
  t.oracle_steps = Get<uint64_t>(j, "oracle_steps", source);
  t.episodes = Get<uint64_t>(j, "episodes", source);
  t.rollouts = Get<uint64_t>(j, "rollouts", source);
  t.groups = Get<uint64_t>(j, "groups", source);
  t.rectifications = Get<uint64_t>(j, "rectifications", source);
  const auto ends = Get<nlohmann::json>(j, "probe_ends", source);
  for (int i = 0; i < kNumEndReasons; ++i) {
    t.probe_ends[i] =
        Get<uint64_t>(ends, EndReasonName(static_cast<EndReason>(i)), source + ": probe_ends");
  }
  const auto seconds = Get<nlohmann::json>(j, "seconds", source);
  const std::string ssource = source + ": seconds";
  t.seconds_render = Get<double>(seconds, "render", ssource);
  t.seconds_env = Get<double>(seconds, "env", ssource);
  t.seconds_inference = Get<double>(seconds, "inference", ssource);
  t.seconds_transport = Get<double>(seconds, "transport", ssource);
  t.wall_seconds = Get<double>(seconds, "wall", ssource);
  // Since wire version 4; a run state written before has neither (zero).
  // A reason added since the state was written (foreign_run: version 5)
  // is zero too.
  if (j.contains("rejected_samples")) {
    const auto rejected = Get<nlohmann::json>(j, "rejected_samples", source);
    for (int i = 0; i < kNumRejectReasons; ++i) {
      const std::string name(transport::RejectReasonName(static_cast<transport::RejectReason>(i)));
      if (!rejected.contains(name) && i == static_cast<int>(transport::RejectReason::kForeignRun)) {
        continue;
      }
      t.rejected_samples[i] = Get<uint64_t>(rejected, name.c_str(), source + ": rejected_samples");
    }
  }
  if (j.contains("weights_skipped"))
    t.weights_skipped = Get<uint64_t>(j, "weights_skipped", source);
  return t;
}

RunStateStore::RunStateStore(fs::path dir) : dir_(std::move(dir)) {}

fs::path RunStateStore::BaseFile(const RunState& s) const {
  return dir_ / Numbered("base", s.sequence, ".ckpt");
}
fs::path RunStateStore::TrainerFile(const RunState& s) const {
  return dir_ / Numbered("trainer", s.sequence, ".ckpt");
}
fs::path RunStateStore::OptimizerFile(const RunState& s) const {
  return dir_ / Numbered("optimizer", s.sequence, ".bin");
}
fs::path RunStateStore::AggregateFile(const RunState& s) const {
  return dir_ / Numbered("aggregate", s.sequence, ".bin");
}

std::optional<RunState> RunStateStore::Load() const {
  const fs::path file = dir_ / "state.json";
  if (!fs::exists(file)) return std::nullopt;
  const std::string source = file.string();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    Fail("{}: not valid JSON ({})", source, e.what());
  }
  RunState s;
  s.sequence = Get<uint64_t>(j, "sequence", source);
  s.finished = Get<std::vector<std::string>>(j, "finished", source);
  const auto evaluations = Get<nlohmann::json>(j, "evaluations", source);
  for (const auto& [stage, means] : evaluations.items()) {
    s.evaluations[stage] = MeanMetricsFromJson(means, source + ": evaluations." + stage);
  }
  s.version = Get<uint64_t>(j, "version", source);
  s.env_steps = Get<uint64_t>(j, "env_steps", source);
  s.next_task_id = Get<uint64_t>(j, "next_task_id", source);
  s.wall_seconds = Get<double>(j, "wall_seconds", source);
  s.metrics_lines = Get<size_t>(j, "metrics_lines", source);
  s.learner_seconds = Get<double>(j, "learner_seconds", source);
  // Absent from run states written before it was recorded: counted from 0.
  s.cpu_seconds = j.contains("cpu_seconds") ? Get<double>(j, "cpu_seconds", source) : 0.0;
  s.actor_totals =
      ActorTotalsFromJson(Get<nlohmann::json>(j, "actors", source), source + ": actors");
  // Absent from run states written before it was recorded: none.
  if (j.contains("actors_last")) {
    for (const auto& a : Get<nlohmann::json>(j, "actors_last", source)) {
      const std::string asource = source + ": actors_last";
      s.actor_last[Get<uint64_t>(a, "actor_id", asource)] =
          ActorTotalsFromJson(Get<nlohmann::json>(a, "counters", asource), asource);
    }
  }
  if (j.contains("phase") && !j["phase"].is_null()) {
    const nlohmann::json& p = j["phase"];
    const std::string psource = source + ": phase";
    PhaseProgress progress;
    progress.phase = Get<std::string>(p, "name", psource);
    progress.updates_done = Get<int>(p, "updates_done", psource);
    progress.iterations_done = Get<int>(p, "iterations_done", psource);
    progress.has_aggregate = Get<bool>(p, "has_aggregate", psource);
    progress.position.epoch = Get<uint64_t>(p, "epoch", psource);
    progress.position.index = Get<uint64_t>(p, "index", psource);
    progress.position.next_task_id = Get<uint64_t>(p, "next_task_id", psource);
    s.phase = progress;
  }
  std::vector<fs::path> needed = {BaseFile(s)};
  if (s.phase) needed.insert(needed.end(), {TrainerFile(s), OptimizerFile(s)});
  if (s.phase && s.phase->has_aggregate) needed.push_back(AggregateFile(s));
  for (const fs::path& f : needed) {
    if (!fs::exists(f)) Fail("{}: names '{}', which is missing", source, f.string());
  }
  return s;
}

void RunStateStore::Save(RunState* state, const std::string& base, const std::string& trainer,
                         const std::string& optimizer, const std::string& aggregate) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) Fail("cannot create '{}': {}", dir_.string(), ec.message());
  ++state->sequence;
  WriteFileAtomic(BaseFile(*state), base);
  if (state->phase) {
    WriteFileAtomic(TrainerFile(*state), trainer);
    WriteFileAtomic(OptimizerFile(*state), optimizer);
    if (state->phase->has_aggregate) WriteFileAtomic(AggregateFile(*state), aggregate);
  }
  nlohmann::json evaluations = nlohmann::json::object();
  for (const auto& [stage, means] : state->evaluations) evaluations[stage] = MeanMetricsJson(means);
  nlohmann::json j = {{"sequence", state->sequence},
                      {"finished", state->finished},
                      {"evaluations", evaluations},
                      {"version", state->version},
                      {"env_steps", state->env_steps},
                      {"next_task_id", state->next_task_id},
                      {"wall_seconds", state->wall_seconds},
                      {"metrics_lines", state->metrics_lines},
                      {"learner_seconds", state->learner_seconds},
                      {"cpu_seconds", state->cpu_seconds},
                      {"actors", ActorTotalsJson(state->actor_totals)},
                      {"actors_last", nlohmann::json::array()},
                      {"phase", nullptr}};
  for (const auto& [id, last] : state->actor_last) {
    j["actors_last"].push_back({{"actor_id", id}, {"counters", ActorTotalsJson(last)}});
  }
  if (state->phase) {
    const PhaseProgress& p = *state->phase;
    j["phase"] = {{"name", p.phase},
                  {"updates_done", p.updates_done},
                  {"iterations_done", p.iterations_done},
                  {"has_aggregate", p.has_aggregate},
                  {"epoch", p.position.epoch},
                  {"index", p.position.index},
                  {"next_task_id", p.position.next_task_id}};
  }
  WriteFileAtomic(dir_ / "state.json", j.dump(2) + "\n");
  // Older sequences are no longer referenced.
  const std::vector<fs::path> keep = {BaseFile(*state), TrainerFile(*state), OptimizerFile(*state),
                                      AggregateFile(*state)};
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    const fs::path& f = entry.path();
    if (f.filename() == "state.json") continue;
    if (std::find(keep.begin(), keep.end(), f) == keep.end()) fs::remove(f, ec);
  }
}

}  // namespace budvln::learner
