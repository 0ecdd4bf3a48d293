#include "core/run_dir.h"

#include <gtest/gtest.h>

#include "core/log.h"

namespace budvln {
namespace {

namespace fs = std::filesystem;

class RunDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    InitLogging("warn");
    RunConfigSection().Declare(&schema_);
    root_ = fs::temp_directory_path() /
            ("budvln_rundir_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override {
    InitLogging("warn");  // drop the file sink before removing its file
    fs::remove_all(root_);
  }
  config::Schema schema_;
  fs::path root_;
};

TEST_F(RunDirTest, CreatesConfigLogAndMetrics) {
  config::Config cfg(schema_);
  {
    RunDir dir = RunDir::Open(root_.string(), "r1", RunDir::Mode::kCreate, cfg);
    dir.AppendMetrics(R"({"update": 1})");
    dir.AppendMetrics(R"({"update": 2})");
    spdlog::warn("hello log");
    spdlog::default_logger()->flush();
  }
  EXPECT_EQ(ReadFile(root_ / "r1" / "config.yaml"), cfg.ToYaml());
  EXPECT_EQ(ReadFile(root_ / "r1" / "metrics.jsonl"), "{\"update\": 1}\n{\"update\": 2}\n");
  EXPECT_NE(ReadFile(root_ / "r1" / "log.txt").find("hello log"), std::string::npos);
}

TEST_F(RunDirTest, NeverOverwritesUnlessAsked) {
  config::Config cfg(schema_);
  RunDir::Open(root_.string(), "r", RunDir::Mode::kCreate, cfg).AppendMetrics("{}");
  EXPECT_THROW(RunDir::Open(root_.string(), "r", RunDir::Mode::kCreate, cfg), Error);
  EXPECT_EQ(ReadFile(root_ / "r" / "metrics.jsonl"), "{}\n");  // untouched
  RunDir::Open(root_.string(), "r", RunDir::Mode::kOverwrite, cfg);
  EXPECT_EQ(ReadFile(root_ / "r" / "metrics.jsonl"), "");
}

TEST_F(RunDirTest, ResumeNeedsAnExistingDirWithTheSameConfig) {
  config::Config cfg(schema_);
  EXPECT_THROW(RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg), Error);
  RunDir::Open(root_.string(), "r", RunDir::Mode::kCreate, cfg).AppendMetrics("{\"a\":1}");
  RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg).AppendMetrics("{\"a\":2}");
  EXPECT_EQ(ReadFile(root_ / "r" / "metrics.jsonl"), "{\"a\":1}\n{\"a\":2}\n");
  config::Config other = config::Config::Load(schema_, "", {"run.seed=99"});
  EXPECT_THROW(RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, other), Error);
}

// A run made before a key existed resumes: the key takes its default. A
// stored key the schema no longer has is an error naming it.
TEST_F(RunDirTest, ResumeFillsKeysAddedSinceTheRunBegan) {
  config::Config cfg(schema_);
  RunDir::Open(root_.string(), "r", RunDir::Mode::kCreate, cfg);
  const fs::path stored = root_ / "r" / "config.yaml";
  config::Schema older;
  RunConfigSection().Declare(&older);
  config::Schema newer = older;
  newer.Add({"run.added_later", config::Type::kInt, int64_t{7}, "a key of a later version"});
  const config::Config now(newer);
  ASSERT_NE(now.ToYaml(), ReadFile(stored));
  EXPECT_NO_THROW(RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, now));
  EXPECT_EQ(ReadFile(stored), now.ToYaml());  // rewritten with the key
  const config::Config changed = config::Config::Load(newer, "", {"run.added_later=8"});
  EXPECT_THROW(RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, changed), Error);
  // Back to the older schema: the stored file now has a key it does not know.
  try {
    RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("added_later"), std::string::npos) << e.what();
  }
}

TEST_F(RunDirTest, RewindKeepsTheFirstLinesAndCountsThem) {
  config::Config cfg(schema_);
  {
    RunDir dir = RunDir::Open(root_.string(), "r", RunDir::Mode::kCreate, cfg);
    for (int i = 1; i <= 4; ++i) dir.AppendMetrics("{\"u\":" + std::to_string(i) + "}");
    EXPECT_EQ(dir.metrics_lines(), 4u);
  }
  RunDir dir = RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg);
  EXPECT_EQ(dir.metrics_lines(), 4u);  // counted on opening
  dir.RewindMetrics(2);
  dir.AppendMetrics("{\"u\":3}");
  EXPECT_EQ(dir.metrics_lines(), 3u);
  EXPECT_EQ(ReadFile(root_ / "r" / "metrics.jsonl"), "{\"u\":1}\n{\"u\":2}\n{\"u\":3}\n");
  // Rewinding past the end is an error that names the file, and loses nothing.
  try {
    dir.RewindMetrics(9);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.jsonl"), std::string::npos) << e.what();
  }
  dir.AppendMetrics("{\"u\":4}");
  EXPECT_EQ(dir.metrics_lines(), 4u);
  EXPECT_EQ(ReadFile(root_ / "r" / "metrics.jsonl"),
            "{\"u\":1}\n{\"u\":2}\n{\"u\":3}\n{\"u\":4}\n");
}

// A run's identity: made with the directory, kept by --resume, new with
// --overwrite; a directory from before run ids gets one; a broken run_id
// file is an error naming it.
TEST_F(RunDirTest, ARunKeepsItsIdAcrossResumesAndANewRunGetsANewOne) {
  config::Config cfg(schema_);
  const RunId first = RunDir::Open(root_.string(), "r", RunDir::Mode::kCreate, cfg).run_id();
  EXPECT_TRUE(first.valid());
  EXPECT_EQ(ReadFile(root_ / "r" / "run_id"), first.Hex() + "\n");
  EXPECT_EQ(RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg).run_id(), first);
  const RunId second = RunDir::Open(root_.string(), "r", RunDir::Mode::kOverwrite, cfg).run_id();
  EXPECT_NE(second, first);
  EXPECT_EQ(RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg).run_id(), second);
  EXPECT_NE(RunDir::Open(root_.string(), "other", RunDir::Mode::kCreate, cfg).run_id(), second);
  fs::remove(root_ / "r" / "run_id");  // made before run ids
  const RunId adopted = RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg).run_id();
  EXPECT_TRUE(adopted.valid());
  EXPECT_EQ(RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg).run_id(), adopted);
  for (const char* broken : {"", "xyz", "00000000000000000000000000000000"}) {
    WriteFileAtomic(root_ / "r" / "run_id", broken);
    try {
      RunDir::Open(root_.string(), "r", RunDir::Mode::kResume, cfg);
      ADD_FAILURE() << "'" << broken << "' accepted as a run id";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("run_id"), std::string::npos) << e.what();
    }
  }
}

TEST(RunIdTest, ParsesWhatItPrintsAndNothingElse) {
  const RunId id = RunId::Random();
  EXPECT_EQ(id.Hex().size(), 32u);
  EXPECT_EQ(RunId::Parse(id.Hex()), id);
  EXPECT_EQ(id.Short(), id.Hex().substr(0, 8));
  const RunId known{0x0123456789abcdefull, 0xfedcba9876543210ull};
  EXPECT_EQ(known.Hex(), "0123456789abcdeffedcba9876543210");
  EXPECT_EQ(RunId::Parse("0123456789ABCDEFfedcba9876543210"), known);
  for (const char* bad :
       {"", "0123", "0123456789abcdeffedcba987654321g", "0123456789abcdeffedcba98765432100",
        "00000000000000000000000000000000"}) {
    EXPECT_EQ(RunId::Parse(bad), std::nullopt) << bad;
  }
  EXPECT_NE(RunId::Random(), RunId::Random());
}

TEST_F(RunDirTest, RejectsPathLikeNames) {
  config::Config cfg(schema_);
  EXPECT_THROW(RunDir::Open(root_.string(), "../x", RunDir::Mode::kCreate, cfg), Error);
  EXPECT_THROW(RunDir::Open(root_.string(), "", RunDir::Mode::kCreate, cfg), Error);
}

TEST(WriteFileAtomicTest, ReplacesWholeFile) {
  const fs::path p = fs::temp_directory_path() / ("budvln_atomic_" + std::to_string(::getpid()));
  WriteFileAtomic(p, "first");
  WriteFileAtomic(p, "second");
  EXPECT_EQ(ReadFile(p), "second");
  EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
  fs::remove(p);
  EXPECT_THROW(ReadFile(p), Error);
}

}  // namespace
}  // namespace budvln
