// The habitat export of a generated dataset, read back as a foreign dataset:
// the end-to-end test of reading real scenes (stage frames, textures,
// habitat .navmesh files). The export lays its files out as habitat does,
// keeps the episode files byte for byte, gives back the baked scene's
// geometry exactly, geodesic distances within 1 cm (from its .navmesh and
// rebuilt from its geometry), passes `dataset check`, gives the same
// oracle metrics and frames that match the original's; it never
// overwrites, refuses bad scene ids, and does not depend on the thread
// count.
#include "gen/habitat_export.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/run_dir.h"
#include "env/dataset.h"
#include "env/dataset_check.h"
#include "env/env.h"
#include "env/habitat_navmesh.h"
#include "env/motion.h"
#include "env/nav_query.h"
#include "env/render/renderer.h"
#include "env/render/texture_bake.h"
#include "env/scene_cache.h"
#include "env/scene_frame.h"
#include "env/scene_io.h"
#include "gen/baselines.h"
#include "gen_testing.h"
#include "testing.h"

namespace budvln::env::gen {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kSeed = 7;
// Coarse textures keep the suite quick; the code path is the default's.
constexpr int kTexelsPerM = 32;

class HabitatExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new budvln::testing::TempDir;
    GenerateDataset(testing::TinyOptions(in(), kSeed, 2));
    summary_ = ExportHabitat(in().string(), out().string(), Options());
  }
  static void TearDownTestSuite() { delete dir_; }
  static HabitatExportOptions Options() {
    HabitatExportOptions o;
    o.name = "tiny";
    o.bake.texels_per_m = kTexelsPerM;
    return o;
  }
  static fs::path in() { return dir_->path() / "in"; }
  static fs::path out() { return dir_->path() / "out"; }
  static fs::path InScenes() { return in() / "scenes"; }
  static fs::path OutScenes() { return out() / "scene_datasets"; }
  static fs::path OutDataset() { return out() / "datasets/tiny"; }

  static budvln::testing::TempDir* dir_;
  static HabitatExportSummary summary_;
};
budvln::testing::TempDir* HabitatExportTest::dir_ = nullptr;
HabitatExportSummary HabitatExportTest::summary_;

NavMeshConfig Source(const std::string& source) {
  NavMeshConfig c;
  c.source = source;
  return c;
}

TEST_F(HabitatExportTest, FilesAreInHabitatsLayoutAndEpisodeFilesAreByteIdentical) {
  EXPECT_EQ(summary_.splits, (std::vector<std::string>{"test", "train", "val_seen", "val_unseen"}));
  const size_t houses =
      kTinySizes.train_houses + kTinySizes.val_unseen_houses + kTinySizes.test_houses;
  EXPECT_EQ(summary_.scene_ids.size(), houses);
  for (const std::string& split : summary_.splits) {
    EXPECT_EQ(ReadFile(OutDataset() / split / (split + ".json.gz")),
              ReadFile(EpisodesPath(in().string(), split)))
        << split;
    EXPECT_EQ(ReadFile(OutDataset() / split / (split + "_gt.json.gz")),
              ReadFile(GroundTruthPath(in().string(), split)))
        << split;
  }
  const nlohmann::json config =
      nlohmann::json::parse(ReadFile(OutScenes() / "gen/gen.scene_dataset_config.json"));
  EXPECT_EQ(config["stages"]["default_attributes"]["up"], nlohmann::json::array({0, 0, 1}));
  EXPECT_EQ(config["stages"]["default_attributes"]["front"], nlohmann::json::array({0, 1, 0}));
  EXPECT_EQ(config["stages"]["paths"][".glb"], nlohmann::json::array({"*/*.glb"}));
  for (const std::string& id : summary_.scene_ids) {
    const fs::path glb = OutScenes() / id;
    EXPECT_TRUE(fs::exists(glb)) << glb;
    EXPECT_FALSE(fs::exists(SemanticPathFor(glb.string()))) << "habitat reads no sidecar";
    EXPECT_TRUE(IsHabitatNavMeshFile(NavMeshPathFor(glb.string()))) << glb;
    const nlohmann::json stage =
        nlohmann::json::parse(ReadFile(fs::path(glb).replace_extension(".stage_config.json")));
    EXPECT_EQ(stage["render_asset"], glb.filename().string());
    // The stage config places it, Z up: file (x, y, z) at world (x, z, -y).
    const StageFrame frame = StageFrameFor(glb.string(), SceneFrame::kHabitat);
    EXPECT_EQ(frame.source, fs::path(glb).replace_extension(".stage_config.json").string());
    EXPECT_EQ(frame.ToWorld({1.f, 2.f, 3.f}), (Vec3f{1.f, 3.f, -2.f}));
  }
  // Per split its episodes and gt, one dataset config, per scene three files.
  EXPECT_EQ(summary_.files.size(), 4u * 2 + 1 + houses * 3);
}

TEST_F(HabitatExportTest, ImportedScenesAreTheBakedScenesExactly) {
  BakeOptions bake;
  bake.texels_per_m = kTexelsPerM;
  for (const std::string& id : summary_.scene_ids) {
    const Scene baked = BakeTextures(LoadScene((InScenes() / id).string()), bake);
    const Scene imported = LoadScene((OutScenes() / id).string(), SceneFrame::kHabitat);
    EXPECT_EQ(imported.vertices, baked.vertices) << id;
    EXPECT_EQ(imported.triangles, baked.triangles) << id;
    EXPECT_EQ(imported.uvs, baked.uvs) << id;
    EXPECT_EQ(imported.triangle_material, baked.triangle_material) << id;
    ASSERT_EQ(imported.materials.size(), baked.materials.size()) << id;
    for (size_t m = 0; m < baked.materials.size(); ++m) {
      // A baked image holds its material's colour, so its factor is written as 1.
      const std::array<uint8_t, 3> white{255, 255, 255};
      EXPECT_EQ(imported.materials[m].rgb,
                baked.materials[m].image >= 0 ? white : baked.materials[m].rgb)
          << id << " material " << m;
      EXPECT_EQ(imported.materials[m].image, baked.materials[m].image) << id << " material " << m;
    }
    ASSERT_EQ(imported.images.size(), baked.images.size()) << id;
    ASSERT_FALSE(baked.images.empty()) << id << ": a generated house has patterned materials";
    for (size_t i = 0; i < baked.images.size(); ++i) {
      EXPECT_EQ(imported.images[i].levels[0].rgb, baked.images[i].levels[0].rgb) << id;
      EXPECT_EQ(imported.images[i].levels.size(), baked.images[i].levels.size()) << id;
    }
    EXPECT_TRUE(imported.rooms.empty() && imported.objects.empty()) << id;
  }
}

// Start-to-goal geodesic distances of every episode, through `cache`.
std::vector<double> Geodesics(const fs::path& root, const std::vector<std::string>& splits,
                              SceneCache* cache) {
  std::vector<double> d;
  for (const std::string& split : splits) {
    for (const Episode& e : ReadDataset(root.string(), split).episodes) {
      NavQuery q(cache->Get(e.scene_id)->navmesh);
      d.push_back(q.GeodesicDistance(ToFloat(e.start_position), ToFloat(e.goal_position)));
    }
  }
  return d;
}

TEST_F(HabitatExportTest, GeodesicsAreWithinOneCentimetreFromTheNavmeshFileAndRebuilt) {
  SceneCache original(InScenes().string(), NavMeshConfig{});
  const std::vector<double> want = Geodesics(in(), summary_.splits, &original);
  ASSERT_FALSE(want.empty());
  for (const char* source : {"habitat", "build"}) {
    SceneCache exported(OutScenes().string(), Source(source));
    const std::vector<double> got = Geodesics(OutDataset(), summary_.splits, &exported);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      ASSERT_TRUE(std::isfinite(want[i])) << i;
      EXPECT_NEAR(got[i], want[i], 0.01) << "navmesh " << source << ", episode " << i;
    }
  }
}

TEST_F(HabitatExportTest, DatasetCheckPassesAndOracleMetricsAreIdentical) {
  SceneCache original(InScenes().string(), NavMeshConfig{});
  SceneCache exported(OutScenes().string(), NavMeshConfig{});
  const EnvConfig env_config;
  const Dataset train = ReadDataset(in().string(), "train");
  const BaselinePriors priors = ComputePriors(train.episodes);
  for (const std::string& split : summary_.splits) {
    const Dataset d = ReadDataset(OutDataset().string(), split);
    const DatasetCheckReport r = CheckDataset(d, &exported, env_config, kDefaultReplayTolerance);
    EXPECT_EQ(r.failed, 0) << split << ": " << (r.problems.empty() ? "" : r.problems[0]);
    EXPECT_LE(r.max_geodesic_mismatch_m, 0.01) << split;
    const auto want = RunBaselines(ReadDataset(in().string(), split).episodes, priors, &original,
                                   env_config, kSeed);
    const auto got = RunBaselines(d.episodes, priors, &exported, env_config, kSeed);
    ASSERT_EQ(got.size(), want.size());
    for (size_t a = 0; a < want.size(); ++a) {
      ForEachField(
          [&](Field f, const auto& g, const auto& w) {
            EXPECT_EQ(g, w) << split << " " << want[a].agent << " " << f.name;
          },
          got[a].mean, want[a].mean);
    }
  }
}

struct Frame {
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
};

Frame Render(const Scene& scene, const Pose& pose) {
  const auto shared = std::make_shared<const Scene>(scene);
  auto renderer = MakeRenderer(RenderConfig{}, SharedRenderScene(shared));
  Frame f{std::vector<uint8_t>(renderer->rgb_size()), std::vector<float>(renderer->depth_size())};
  renderer->Render(pose, f.rgb, f.depth);
  return f;
}

double MeanAbsDifference(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int{a[i]} - int{b[i]});
  return sum / static_cast<double>(a.size());
}

// The import draws the baked scene's pixels exactly (lit by the headlight,
// as any scene without rooms), the original's depth, and the original's
// colours up to the baking's filtering when both are lit alike.
TEST_F(HabitatExportTest, FramesMatchTheOriginalsGeometryAndTextures) {
  const Dataset d = ReadDataset(OutDataset().string(), "val_unseen");
  BakeOptions bake;
  bake.texels_per_m = kTexelsPerM;
  int frames = 0;
  for (size_t i = 0; i < d.episodes.size(); i += 3) {
    const Episode& e = d.episodes[i];
    const Pose pose{ToFloat(e.start_position), YawFromQuaternion(e.start_rotation)};
    Scene original = LoadScene((InScenes() / e.scene_id).string());
    const Frame lit = Render(original, pose);
    original.rooms.clear();
    const Frame headlit = Render(original, pose);
    const Frame baked = Render(BakeTextures(original, bake), pose);
    const Frame imported =
        Render(LoadScene((OutScenes() / e.scene_id).string(), SceneFrame::kHabitat), pose);
    EXPECT_EQ(imported.rgb, baked.rgb) << e.episode_id;
    EXPECT_EQ(imported.depth, lit.depth) << e.episode_id;
    const double filtering = MeanAbsDifference(imported.rgb, headlit.rgb);
    EXPECT_LT(filtering, 6.0) << e.episode_id;
    EXPECT_NE(imported.rgb, lit.rgb) << "rooms' lights are not exported";
    std::printf("episode %lld: mean |imported - original| %.2f levels, lit alike\n",
                static_cast<long long>(e.episode_id), filtering);
    ++frames;
  }
  EXPECT_GE(frames, 2);
}

TEST_F(HabitatExportTest, NeverOverwritesAndNamesTheFirstFileThatExists) {
  const fs::path episodes = OutDataset() / "train/train.json.gz";
  const std::string before = ReadFile(episodes);
  try {
    ExportHabitat(in().string(), out().string(), Options());
    FAIL() << "a second export into the same folder must fail";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exists; export-habitat never overwrites"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ReadFile(episodes), before);
}

TEST_F(HabitatExportTest, TheFilesDoNotDependOnTheThreadCount) {
  budvln::testing::TempDir dir;
  HabitatExportOptions o = Options();
  o.splits = {"val_unseen", "test"};
  o.threads = 1;
  ExportHabitat(in().string(), (dir.path() / "one").string(), o);
  o.threads = 2;
  ExportHabitat(in().string(), (dir.path() / "many").string(), o);
  const auto one = testing::ReadTree(dir.path() / "one");
  const size_t houses = kTinySizes.val_unseen_houses + kTinySizes.test_houses;
  EXPECT_EQ(one.size(), 2u * 2 + 1 + houses * 3);
  EXPECT_EQ(testing::ReadTree(dir.path() / "many"), one);
  // And they are the files of the full export.
  for (const auto& [name, bytes] : one) EXPECT_EQ(ReadFile(out() / name), bytes) << name;
}

TEST_F(HabitatExportTest, RefusesSceneIdsOutsideAHabitatDatasetFolder) {
  budvln::testing::TempDir dir;
  Dataset d = ReadDataset(in().string(), "val_seen");
  d.episodes.resize(1);
  d.has_gt = false;
  for (const char* id : {"house.glb", "../house/house.glb", "/abs/house.glb", "gen/house.ply"}) {
    d.episodes[0].scene_id = id;
    WriteEpisodesFile(d, dir.path().string());
    try {
      ExportHabitat(dir.path().string(), (dir.path() / "out").string(), {});
      ADD_FAILURE() << id << " was accepted";
    } catch (const Error& err) {
      const std::string what = err.what();
      const std::string want =
          fmt::format("val_seen.json.gz: episode {}: scene_id '{}'", d.episodes[0].episode_id, id);
      EXPECT_NE(what.find(want), std::string::npos) << what;
    }
    EXPECT_FALSE(fs::exists(dir.path() / "out")) << id << ": nothing is written";
  }
}

}  // namespace
}  // namespace budvln::env::gen
