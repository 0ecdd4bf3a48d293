// The fixture of the end-to-end run tests: the tiny dataset generated once
// per test suite, a run root per test, and readers of what runs write.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/run_dir.h"
#include "testing.h"

namespace budvln {

namespace fs = std::filesystem;

// The tiny dataset, generated once per test suite.
class RunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new testing::TempDir();
    const auto r =
        testing::RunBudvln("generate --preset tiny --quiet --out " + data_->path().string());
    ASSERT_EQ(r.code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete data_;
    data_ = nullptr;
  }

  // A config for a small run under runs_: `data_fields` are more keys of the
  // data section (YAML flow style, e.g. "eval_splits: [train]"), `extra` more
  // sections. (A section may appear once: config files reject duplicates.)
  fs::path WriteConfig(const std::string& data_fields, const std::string& extra) {
    const fs::path file = runs_.path() / "config.yaml";
    testing::WriteText(file, "run: {root: " + runs_.path().string() +
                                 ", name: r, seed: 5, threads: 1, log_level: warn}\n"
                                 "data: {dir: " +
                                 data_->path().string() + ", generate_preset: ''" +
                                 (data_fields.empty() ? "" : ", " + data_fields) +
                                 "}\n"
                                 "env: {scenes_dir: " +
                                 (data_->path() / "scenes").string() + "}\n" + extra);
    return file;
  }

  std::vector<nlohmann::json> Metrics(const std::string& name = "r") const {
    std::ifstream in(runs_.path() / name / "metrics.jsonl");
    std::vector<nlohmann::json> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    return lines;
  }

  static inline testing::TempDir* data_ = nullptr;
  testing::TempDir runs_;
};

inline double EvalSuccess(const std::vector<nlohmann::json>& metrics, const std::string& tag) {
  for (const auto& j : metrics) {
    if (j["phase"] == "eval" && j["tag"] == tag) return j["metrics"]["sr"].get<double>();
  }
  ADD_FAILURE() << "no evaluation tagged " << tag;
  return -1;
}

// metrics.jsonl without the fields that measure time (the actors' counters
// arrive with heartbeats, so when they are sampled is timing too).
inline std::vector<std::string> Timeless(const std::vector<nlohmann::json>& metrics) {
  std::vector<std::string> out;
  for (nlohmann::json j : metrics) {
    for (const char* key : {"wall_seconds", "learner_seconds", "actors", "inbox", "resent_tasks",
                            "rejected_samples", "weights_latency", "cpu_seconds"}) {
      j.erase(key);
    }
    out.push_back(j.dump());
  }
  return out;
}

inline int Sequence(const fs::path& run) {
  try {
    return nlohmann::json::parse(ReadFile(run / "state" / "state.json"))["sequence"].get<int>();
  } catch (const std::exception&) {
    return 0;  // not written yet (or being replaced)
  }
}

}  // namespace budvln
