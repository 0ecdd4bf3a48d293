#include "core/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace budvln::config {
namespace {

struct TrainCfg {
  double lr = 1e-3;
  int updates = 100;
  bool eval = true;
  std::string method = "budvln";
  std::vector<int> sizes = {32, 64};
};

struct EnvCfg {
  double step_m = 0.25;
  int max_steps = 500;
  std::string name = "grid";
};

const Section<TrainCfg>& TrainSection() {
  static const auto* s =
      &(new Section<TrainCfg>("train"))
           ->Key("lr", &TrainCfg::lr, "learning rate", {.min = 0, .max = 1})
           .Key("updates", &TrainCfg::updates, "updates", {.min = 1})
           .Key("eval", &TrainCfg::eval, "evaluate")
           .Key("method", &TrainCfg::method, "method", {.choices = {"budvln", "il", "dagger"}})
           .Key("sizes", &TrainCfg::sizes, "sizes", {.min = 1});
  return *s;
}

const Section<EnvCfg>& EnvSection() {
  static const auto* s = &(new Section<EnvCfg>("env.motion"))
                              ->Key("step_m", &EnvCfg::step_m, "step", {.min = 0.01})
                              .Key("max_steps", &EnvCfg::max_steps, "limit", {.min = 1})
                              .Key("name", &EnvCfg::name, "free text");
  return *s;
}

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    TrainSection().Declare(&schema_);
    EnvSection().Declare(&schema_);
    dir_ = std::filesystem::temp_directory_path() /
           ("budvln_config_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& text) {
    const auto p = dir_ / "c.yaml";
    std::ofstream(p) << text;
    return p.string();
  }

  // The message of the Error that `f` throws (fails the test if none).
  template <typename F>
  std::string ErrorOf(F f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    ADD_FAILURE() << "no Error thrown";
    return "";
  }

  Schema schema_;
  std::filesystem::path dir_;
};

TEST_F(ConfigTest, DefaultsComeFromTheStruct) {
  Config c(schema_);
  EXPECT_DOUBLE_EQ(c.GetFloat("train.lr"), 1e-3);
  EXPECT_EQ(c.GetInt("env.motion.max_steps"), 500);
  EXPECT_EQ(c.Origin("train.lr"), "default");
  const TrainCfg t = TrainSection().Read(c);
  EXPECT_EQ(t.method, "budvln");
  EXPECT_EQ(t.sizes, (std::vector<int>{32, 64}));
}

TEST_F(ConfigTest, ValidFileIsRead) {
  const auto path = Write(
      "train:\n  lr: 0.5\n  updates: 7\n  eval: false\n  method: il\n  sizes: [1, 2, 3]\n"
      "env:\n  motion:\n    step_m: 0.5\n");
  Config c = Config::Load(schema_, path, {});
  const TrainCfg t = TrainSection().Read(c);
  EXPECT_DOUBLE_EQ(t.lr, 0.5);
  EXPECT_EQ(t.updates, 7);
  EXPECT_FALSE(t.eval);
  EXPECT_EQ(t.method, "il");
  EXPECT_EQ(t.sizes, (std::vector<int>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(EnvSection().Read(c).step_m, 0.5);
  EXPECT_EQ(EnvSection().Read(c).max_steps, 500);  // untouched default
  EXPECT_EQ(c.Origin("train.updates"), path + ":3");
}

TEST_F(ConfigTest, OverridesApplyAfterTheFile) {
  const auto path = Write("train:\n  lr: 0.5\n");
  Config c = Config::Load(schema_, path, {"train.lr=0.25", "train.sizes=[8]", "train.eval=no"});
  EXPECT_DOUBLE_EQ(c.GetFloat("train.lr"), 0.25);
  EXPECT_EQ(c.GetIntList("train.sizes"), (std::vector<int64_t>{8}));
  EXPECT_FALSE(c.GetBool("train.eval"));
  EXPECT_EQ(c.Origin("train.lr"), "--set");
}

TEST_F(ConfigTest, UnknownKeySuggestsTheClosest) {
  const auto path = Write("train:\n  lr: 0.5\n  updatse: 3\n");
  const std::string msg = ErrorOf([&] { Config::Load(schema_, path, {}); });
  EXPECT_EQ(msg, path + ":3: unknown key 'train.updatse' (did you mean 'train.updates'?)");
}

// Found by fuzz/config_fuzz.cc: a key with a NUL and a quoted newline made a
// two-line message.
TEST_F(ConfigTest, AKeyWithControlCharactersGivesAOneLineError) {
  for (const std::string& text :
       {std::string("train:\n  \"up\\nx\": 3\n"), std::string("train:\n  up") + '\0' + "x: 3\n"}) {
    const auto path = Write(text);
    const std::string msg = ErrorOf([&] { Config::Load(schema_, path, {}); });
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_NE(msg.find(":2: "), std::string::npos) << msg;
  }
}

TEST_F(ConfigTest, UnknownSectionIsNamed) {
  const auto path = Write("trian:\n  lr: 0.5\n");
  const std::string msg = ErrorOf([&] { Config::Load(schema_, path, {}); });
  EXPECT_EQ(msg, path + ":1: unknown key 'trian' (did you mean 'train'?)");
}

TEST_F(ConfigTest, ARepeatedKeyIsAnErrorNotASilentChoice) {
  const auto path = Write("train:\n  lr: 0.5\ntrain: {updates: 3}\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, path, {}); }),
            path + ":3: duplicate key 'train' (each key may appear once in a mapping)");
  const auto inner = Write("train: {lr: 0.5, lr: 0.25}\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, inner, {}); }),
            inner + ":1: duplicate key 'train.lr' (each key may appear once in a mapping)");
}

// YAML allows a mapping or a list as a key ("? ..."); found by the config
// fuzzer, where it had escaped as yaml-cpp's conversion exception.
TEST_F(ConfigTest, AKeyThatIsNotANameIsAnError) {
  const auto top = Write("? interfaces: []\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, top, {}); }),
            top + ":1: a key is not a name (a mapping or a list used as a key)");
  const auto inner = Write("train:\n  ? [lr]\n  : 0.5\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, inner, {}); }),
            inner + ":2: a key under 'train' is not a name (a mapping or a list used as a key)");
}

TEST_F(ConfigTest, FarFetchedKeyGetsNoSuggestion) {
  const auto path = Write("completely_different_thing: 1\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, path, {}); }),
            path + ":1: unknown key 'completely_different_thing'");
}

TEST_F(ConfigTest, TypeErrorNamesLineAndKey) {
  const auto path = Write("env:\n  motion:\n    max_steps: many\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, path, {}); }),
            path + ":3: key 'env.motion.max_steps': expected an integer, got 'many'");
  const auto path2 = Write("train:\n  updates: 1.5\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, path2, {}); }),
            path2 + ":2: key 'train.updates': expected an integer, got '1.5'");
  const auto path3 = Write("train:\n  sizes: 4\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, path3, {}); }),
            path3 + ":2: key 'train.sizes': expected a list of integers, got 4");
}

TEST_F(ConfigTest, RangeAndChoiceErrors) {
  const auto path = Write("train:\n  lr: 2\n");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, path, {}); }),
            path + ":2: key 'train.lr': 2 is above the maximum 1");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, "", {"train.method=ppo"}); }),
            "--set train.method=ppo: key 'train.method': 'ppo' is not one of: budvln, il, dagger");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, "", {"train.lr=.nan"}); }),
            "--set train.lr=.nan: key 'train.lr': nan is not a finite number");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, "", {"train.sizes=[4, 0]"}); }),
            "--set train.sizes=[4, 0]: key 'train.sizes': 0 is below the minimum 1");
}

TEST_F(ConfigTest, BadOverrides) {
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, "", {"train.lrr=1"}); }),
            "--set train.lrr=1: unknown key 'train.lrr' (did you mean 'train.lr'?)");
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, "", {"train.lr"}); }),
            "--set train.lr: expected key=value");
}

TEST_F(ConfigTest, MissingFile) {
  const std::string missing = (dir_ / "nope.yaml").string();
  EXPECT_EQ(ErrorOf([&] { Config::Load(schema_, missing, {}); }),
            "cannot open config file '" + missing + "': No such file or directory");
}

TEST_F(ConfigTest, InvalidYamlNamesTheLine) {
  const auto path = Write("train:\n  lr: [1, 2\n");
  const std::string msg = ErrorOf([&] { Config::Load(schema_, path, {}); });
  EXPECT_EQ(msg.rfind(path + ":", 0), 0u) << msg;
  EXPECT_NE(msg.find("invalid YAML"), std::string::npos) << msg;
}

// A value with a control character would not read back the same from
// ToYaml (found by fuzz/config_fuzz.cc: a lone carriage return kept in a
// plain scalar): it is an error naming the key.
TEST_F(ConfigTest, AValueWithAControlCharacterIsAnErrorNamingTheKey) {
  for (const std::string& text : {std::string("env:\n  motion:\n    name: grid\r  # note\n"),
                                  std::string("env:\n  motion:\n    name: \"a\\tb\"\n")}) {
    const auto path = Write(text);
    const std::string msg = ErrorOf([&] { Config::Load(schema_, path, {}); });
    EXPECT_NE(msg.find("key 'env.motion.name'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("control character"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  EXPECT_EQ(Config::Load(schema_, Write("env:\n  motion:\n    name: a b\n"), {})
                .GetString("env.motion.name"),
            "a b");
}

TEST_F(ConfigTest, ToYamlRoundTrips) {
  Config c = Config::Load(schema_, "", {"train.lr=0.1", "env.motion.step_m=0.3"});
  const auto path = Write(c.ToYaml(/*docs=*/true));
  Config back = Config::Load(schema_, path, {});
  EXPECT_EQ(back.ToYaml(), c.ToYaml());
  EXPECT_DOUBLE_EQ(back.GetFloat("train.lr"), 0.1);
}

TEST(EditDistanceTest, Basics) {
  EXPECT_EQ(EditDistance("", ""), 0u);
  EXPECT_EQ(EditDistance("abc", "abc"), 0u);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("lr", ""), 2u);
}

}  // namespace
}  // namespace budvln::config
