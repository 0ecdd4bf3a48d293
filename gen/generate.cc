#include "gen/generate.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"
#include "core/rng.h"
#include "core/tsan.h"
#include "env/dataset.h"
#include "env/motion.h"
#include "env/scene_io.h"
#include "env/vocab.h"
#include "gen/path_events.h"
#include "gen/visibility.h"

namespace budvln::env::gen {
namespace {

// The address of the TSan happens-before annotations around the parallel
// loops. Not a local: a worker that already exists (the second loop's) would
// have to read a local's address from the loop body's captures before its
// acquire, which TSan rightly reports. Shared by concurrent calls, which only
// adds edges.
int tsan_sync = 0;

const std::string kSplitNames[kNumSplits] = {"train", "val_seen", "val_unseen", "test"};

// `total` items over `n` bins, the first bins one larger when it does not divide.
int Share(int64_t total, int n, int i) {
  return static_cast<int>(total / n + (i < total % n ? 1 : 0));
}

int64_t CeilDiv(int64_t a, int64_t b) { return (a + b - 1) / b; }

std::string GlbPath(const std::string& out_dir, int index) {
  return (std::filesystem::path(out_dir) / "scenes" / SceneId(index) / (SceneName(index) + ".glb"))
      .string();
}

// What survives of a house once its scene is written: its paths, its split.
struct HouseResult {
  Split role = Split::kTrain;
  int32_t rooms = 0, objects = 0, attempts = 0;
  std::map<Split, std::vector<PathDraft>> paths;
};

}  // namespace

const std::string& SplitName(Split split) { return kSplitNames[static_cast<int>(split)]; }

HouseEpisodes GenerateHouseEpisodes(int index, uint64_t seed, const std::map<Split, int>& counts,
                                    const GenConfig& config, const EnvConfig& env_config,
                                    const NavMeshConfig& nav_config) {
  HouseEpisodes out;
  out.house = GenerateHouse(index, seed, config, nav_config);
  const Visibility vis(out.house.scene);
  const uint64_t house_seed = MixSeed(seed, static_cast<uint64_t>(index));
  for (const auto& [split, count] : counts) {
    if (count == 0) continue;
    Rng path_rng = Rng::Stream(house_seed, "paths/" + SplitName(split));
    std::vector<PathPlan> plans = PlanPaths(out.house, count, config, env_config, &path_rng);
    auto& drafts = out.paths[split];
    for (size_t j = 0; j < plans.size(); ++j) {
      PathDraft d;
      d.plan = std::move(plans[j]);
      const PathAnalysis a = AnalyzePath(out.house.scene, vis, d.plan, config);
      Rng rng = Rng::Stream(house_seed, "instructions/" + SplitName(split), j);
      for (int k = 0; k < config.instructions_per_path; ++k) {
        const Style style = rng.Bernoulli(config.rxr_fraction) ? Style::kRxr : Style::kR2r;
        Instruction ins = WriteInstruction(out.house.scene, a, style, &rng);
        std::vector<Vec3f> points;
        for (const Mention& m : ins.mentions) points.push_back(a.samples[m.sample]);
        d.instructions.push_back(std::move(ins));
        d.mention_points.push_back(std::move(points));
      }
      drafts.push_back(std::move(d));
    }
  }
  return out;
}

DatasetSummary GenerateDataset(const GenerateOptions& o, const Progress& progress) {
  const PresetSizes& s = o.sizes;
  const int ipp = o.gen.instructions_per_path;
  const int houses = s.train_houses + s.val_unseen_houses + s.test_houses;
  // Paths per house and split.
  std::vector<std::map<Split, int>> counts(houses);
  std::vector<Split> role(houses);
  auto assign = [&](int first, int n, Split split, int64_t episodes, Split as) {
    for (int i = 0; i < n; ++i) {
      role[first + i] = as;
      counts[first + i][split] = Share(CeilDiv(episodes, ipp), n, i);
    }
  };
  assign(0, s.train_houses, Split::kTrain, s.train_episodes, Split::kTrain);
  assign(0, s.train_houses, Split::kValSeen, s.val_seen_episodes, Split::kTrain);
  assign(s.train_houses, s.val_unseen_houses, Split::kValUnseen, s.val_unseen_episodes,
         Split::kValUnseen);
  assign(s.train_houses + s.val_unseen_houses, s.test_houses, Split::kTest, s.test_episodes,
         Split::kTest);

  std::vector<std::optional<HouseResult>> results(houses);
  std::mutex progress_mu;
  int done = 0;
  tbb::task_arena arena(o.gen.threads);
  // The loop body exists before the release: parallel_for hands its workers
  // a reference to it, so its captures are ordered before their reads.
  auto house = [&](int i) {
    BUDVLN_TSAN_ACQUIRE(&tsan_sync);
    HouseEpisodes he = GenerateHouseEpisodes(i, o.seed, counts[i], o.gen, o.env, o.navmesh);
    const std::string glb = GlbPath(o.out_dir, i);
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(glb).parent_path(), ec);
    if (ec) Fail("{}: cannot create directory: {}", glb, ec.message());
    SaveScene(he.house.scene, glb);
    he.house.navmesh->Save(NavMeshPathFor(glb));
    HouseResult r;
    r.role = role[i];
    r.rooms = static_cast<int32_t>(he.house.scene.rooms.size());
    r.objects = static_cast<int32_t>(he.house.scene.objects.size());
    r.attempts = he.house.attempts;
    r.paths = std::move(he.paths);
    results[i] = std::move(r);
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mu);
      progress(++done, houses);
    }
    BUDVLN_TSAN_RELEASE(&tsan_sync);
  };
  BUDVLN_TSAN_RELEASE(&tsan_sync);
  arena.execute([&] { tbb::parallel_for(0, houses, house); });
  BUDVLN_TSAN_ACQUIRE(&tsan_sync);

  // Episodes in split order, house order, path order, instruction order.
  DatasetSummary summary;
  summary.houses = houses;
  std::map<Split, std::vector<Episode>> episodes;
  const int64_t wanted[kNumSplits] = {s.train_episodes, s.val_seen_episodes, s.val_unseen_episodes,
                                      s.test_episodes};
  int64_t next_episode = 1, next_trajectory = 1;
  std::vector<std::string> texts;
  for (int sp = 0; sp < kNumSplits; ++sp) {
    const Split split = static_cast<Split>(sp);
    auto& list = episodes[split];
    for (int i = 0; i < houses; ++i) {
      auto it = results[i]->paths.find(split);
      if (it == results[i]->paths.end()) continue;
      for (const PathDraft& d : it->second) {
        const int64_t trajectory = next_trajectory++;
        for (const Instruction& ins : d.instructions) {
          if (static_cast<int64_t>(list.size()) == wanted[sp]) break;
          Episode e;
          e.episode_id = next_episode++;
          e.trajectory_id = trajectory;
          e.scene_id = SceneId(i) + "/" + SceneName(i) + ".glb";
          e.start_position = d.plan.start;
          e.start_rotation = QuaternionFromYaw(d.plan.start_yaw);
          e.goal_position = d.plan.goal;
          e.goal_radius = o.env.success_distance_m;
          e.geodesic_distance = d.plan.geodesic;
          e.reference_path = d.plan.reference_path;
          e.instruction_text = ins.text;
          e.gt_actions = d.plan.gt_actions;
          e.gt_locations = d.plan.gt_locations;
          e.gt_forward_steps = d.plan.gt_forward_steps;
          texts.push_back(ins.text);
          list.push_back(std::move(e));
        }
      }
    }
    summary.episodes[split] = static_cast<int64_t>(list.size());
  }
  const Vocab vocab = Vocab::FromTexts(texts);
  summary.vocab_size = static_cast<int64_t>(vocab.size());
  std::vector<Dataset> datasets;
  for (auto& [split, list] : episodes) {
    Dataset& d = datasets.emplace_back();
    d.split = SplitName(split);
    d.vocab = vocab;
    d.has_gt = true;
    d.episodes = std::move(list);
  }
  // The files are pure functions of their datasets: tokens, then the
  // episodes and ground-truth files of every split (JSON + gzip, a quarter of
  // the single-thread time of the r2r preset), in parallel.
  const int num_files = 2 * static_cast<int>(datasets.size());
  // As above: the bodies exist before the release.
  auto encode = [&](int k) {
    BUDVLN_TSAN_ACQUIRE(&tsan_sync);
    for (Episode& e : datasets[k].episodes) {
      e.instruction_tokens = vocab.Encode(e.instruction_text, o.env.max_instruction_tokens);
    }
    BUDVLN_TSAN_RELEASE(&tsan_sync);
  };
  auto write = [&](int k) {
    BUDVLN_TSAN_ACQUIRE(&tsan_sync);
    const Dataset& d = datasets[k / 2];
    if (k % 2 == 0) {
      WriteEpisodesFile(d, o.out_dir);
    } else {
      WriteGroundTruthFile(d, o.out_dir);
    }
    BUDVLN_TSAN_RELEASE(&tsan_sync);
  };
  BUDVLN_TSAN_RELEASE(&tsan_sync);
  arena.execute([&] {
    tbb::parallel_for(0, static_cast<int>(datasets.size()), encode);
    tbb::parallel_for(0, num_files, write);
  });
  BUDVLN_TSAN_ACQUIRE(&tsan_sync);

  nlohmann::json hj = nlohmann::json::array();
  for (int i = 0; i < houses; ++i) {
    const HouseResult& r = *results[i];
    ++summary.split_houses[r.role];
    summary.house_attempts += r.attempts;
    hj.push_back({{"scene_id", SceneId(i) + "/" + SceneName(i) + ".glb"},
                  {"split", SplitName(r.role)},
                  {"rooms", r.rooms},
                  {"objects", r.objects},
                  {"layout_attempts", r.attempts}});
  }
  const std::string houses_path = (std::filesystem::path(o.out_dir) / "houses.json").string();
  std::string text = hj.dump(1) + "\n";
  const std::string tmp = houses_path + ".tmp";
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) Fail("{}: cannot open for writing", tmp);
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) Fail("{}: write failed", tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, houses_path, ec);
  if (ec) Fail("{}: cannot rename: {}", houses_path, ec.message());
  return summary;
}

}  // namespace budvln::env::gen
