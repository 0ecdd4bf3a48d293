#include "learner/run_state.h"

#include <algorithm>

#include "core/error.h"
#include "core/run_dir.h"
#include "env/record_json.h"

namespace budvln::learner {

namespace fs = std::filesystem;

namespace {

// state.json's layout: its keys are RunState's field list (run_state.h);
// the number changes whenever that list does.
constexpr int kStateFormat = 1;

std::string Numbered(const char* stem, uint64_t sequence, const char* ext) {
  return std::string(stem) + "-" + std::to_string(sequence) + ext;
}

}  // namespace

bool RunState::Finished(const std::string& stage) const {
  return std::find(finished.begin(), finished.end(), stage) != finished.end();
}

nlohmann::json MeanMetricsJson(const env::MeanMetrics& m) { return env::ToJson(m); }

env::MeanMetrics MeanMetricsFromJson(const nlohmann::json& j, const std::string& source) {
  env::MeanMetrics m;
  env::FromJson(j, source, &m);
  return m;
}

nlohmann::json RejectedJson(const std::array<uint64_t, kNumRejectReasons>& counts) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < kNumRejectReasons; ++i) j[kRejectReasonNames[i]] = counts[i];
  return j;
}

nlohmann::json ActorTotalsJson(const Status& t) { return env::ToJson(t, env::Members::kCounters); }

Status ActorTotalsFromJson(const nlohmann::json& j, const std::string& source) {
  Status t;
  env::FromJson(j, source, &t, env::Members::kCounters);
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
  const int format = j.is_object() && j.contains("format") && j["format"].is_number_integer()
                         ? j["format"].get<int>()
                         : 0;
  if (format != kStateFormat) {
    Fail(
        "{}: written by another version of budvln (state format {}, this one reads {}); "
        "resume the run with that version, or start it again",
        source, format, kStateFormat);
  }
  RunState s;
  env::FromJson(j, source, &s);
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
  nlohmann::json j = env::ToJson(*state);
  j["format"] = kStateFormat;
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
