// Paths and instructions of generated houses: the oracle's ground truth
// reaches every goal, every landmark named exists, is visible from where it
// is mentioned and is identifiable, and lengths fall in the stated ranges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "env/env.h"
#include "env/motion.h"
#include "gen/generate.h"
#include "gen/path_events.h"
#include "gen/phrases.h"
#include "gen/visibility.h"

namespace budvln::env::gen {
namespace {

constexpr uint64_t kSeed = 11;
constexpr int kHouses = 3;
constexpr int kPathsPerHouse = 12;

const std::vector<HouseEpisodes>& Houses() {
  static const auto* houses = [] {
    auto* v = new std::vector<HouseEpisodes>;
    GenConfig config;
    config.rxr_fraction = 0.3;
    for (int i = 0; i < kHouses; ++i) {
      v->push_back(GenerateHouseEpisodes(i, kSeed, {{Split::kTrain, kPathsPerHouse}}, config,
                                         EnvConfig{}, NavMeshConfig{}));
    }
    return v;
  }();
  return *houses;
}

TEST(Episodes, OracleGroundTruthReachesEveryGoal) {
  const GenConfig config;
  for (const HouseEpisodes& h : Houses()) {
    const auto& paths = h.paths.at(Split::kTrain);
    ASSERT_EQ(static_cast<int>(paths.size()), kPathsPerHouse);
    Env env(h.house.navmesh, EnvConfig{});
    for (const PathDraft& d : paths) {
      const PathPlan& p = d.plan;
      EXPECT_GE(p.geodesic, config.min_geodesic_m);
      EXPECT_LE(p.geodesic, config.max_geodesic_m);
      EXPECT_NE(p.start_room, p.goal_room);
      ASSERT_GE(p.reference_path.size(), 2u);
      EXPECT_EQ(p.reference_path.front(), p.start);
      EXPECT_EQ(p.reference_path.back(), p.goal);
      for (size_t k = 1; k + 1 < p.reference_path.size(); ++k) {
        const auto& a = p.reference_path[k - 1];
        const auto& b = p.reference_path[k];
        const double gap = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[2] - b[2]) * (a[2] - b[2]));
        EXPECT_LE(gap, config.waypoint_spacing_m + 1e-3);
      }
      // Replaying the ground-truth actions in a fresh Env ends within 3 m.
      Episode ep;
      ep.start_position = p.start;
      ep.start_rotation = QuaternionFromYaw(p.start_yaw);
      ep.goal_position = p.goal;
      ep.reference_path = p.reference_path;
      ep.gt_locations = p.gt_locations;
      env.Reset(ep);
      ASSERT_EQ(p.gt_actions.back(), static_cast<uint8_t>(Action::kStop));
      for (uint8_t a : p.gt_actions) env.Step(static_cast<Action>(a));
      EXPECT_TRUE(env.done());
      EXPECT_LT(env.distance_to_goal(), 3.0);
      EXPECT_EQ(env.Metrics().success, 1.0);
      EXPECT_EQ(env.positions(), p.gt_locations);
      EXPECT_EQ(static_cast<int>(p.gt_locations.size()), p.gt_forward_steps + 1);
    }
  }
}

TEST(Episodes, LandmarksExistAreVisibleAndIdentifiable) {
  int mentions = 0;
  for (const HouseEpisodes& h : Houses()) {
    const Scene& scene = h.house.scene;
    const Visibility vis(scene);
    for (const PathDraft& d : h.paths.at(Split::kTrain)) {
      ASSERT_EQ(d.instructions.size(), d.mention_points.size());
      for (size_t i = 0; i < d.instructions.size(); ++i) {
        const Instruction& ins = d.instructions[i];
        ASSERT_EQ(ins.mentions.size(), d.mention_points[i].size());
        for (size_t m = 0; m < ins.mentions.size(); ++m) {
          const int32_t id = ins.mentions[m].object;
          ASSERT_GE(id, 0);
          ASSERT_LT(id, static_cast<int32_t>(scene.objects.size()));
          const SceneObject& o = scene.objects[id];
          EXPECT_TRUE(vis.Visible(d.mention_points[i][m], id)) << o.category << " " << ins.text;
          EXPECT_TRUE(Identifiable(scene, id)) << o.category << " " << o.color;
          // The instruction says the colour unless the category alone is unique.
          if (!CategoryUnique(scene, id)) {
            EXPECT_NE(ins.text.find(o.color), std::string::npos) << ins.text;
          }
          ++mentions;
        }
      }
    }
  }
  EXPECT_GT(mentions, kHouses * kPathsPerHouse) << "most instructions name a landmark";
}

TEST(Episodes, RoomsOfARepeatedTypeAreToldApartByAVisibleLandmark) {
  int told_apart = 0;
  for (const HouseEpisodes& h : Houses()) {
    const Scene& scene = h.house.scene;
    const Visibility vis(scene);
    for (const PathDraft& d : h.paths.at(Split::kTrain)) {
      const PathAnalysis a = AnalyzePath(scene, vis, d.plan, GenConfig{});
      for (const PathEvent& e : a.events) {
        if (e.kind != PathEvent::kEnterRoom) continue;
        if (RoomsOfType(scene, e.room) == 1) {
          EXPECT_EQ(e.object, -1);
          continue;
        }
        if (e.object < 0) continue;  // no landmark of its own in sight: the room is named alone
        ++told_apart;
        EXPECT_EQ(scene.objects[e.object].room, e.room);
        EXPECT_TRUE(UniqueAmongRoomsOfType(scene, e.object));
        ASSERT_GE(e.seen_from, 0);
        EXPECT_TRUE(vis.Visible(a.samples[e.seen_from], e.object));
      }
    }
  }
  EXPECT_GT(told_apart, 0);
}

TEST(Episodes, InstructionAndPathLengthsFallInRange) {
  double geodesic = 0, r2r_words = 0;
  int paths = 0, r2r = 0, rxr = 0;
  std::set<std::string> texts;
  for (const HouseEpisodes& h : Houses()) {
    for (const PathDraft& d : h.paths.at(Split::kTrain)) {
      geodesic += d.plan.geodesic;
      ++paths;
      for (const Instruction& ins : d.instructions) {
        const int w = CountWords(ins.text);
        texts.insert(ins.text);
        if (ins.style == Style::kR2r) {
          EXPECT_GE(w, kR2rMinWords) << ins.text;
          EXPECT_LE(w, kR2rMaxWords) << ins.text;
          r2r_words += w;
          ++r2r;
        } else {
          EXPECT_GE(w, kRxrMinWords) << ins.text;
          ++rxr;
        }
      }
    }
  }
  EXPECT_GT(r2r, 0);
  EXPECT_GT(rxr, 0);
  const double mean_geodesic = geodesic / paths;
  EXPECT_GT(mean_geodesic, 8.0);
  EXPECT_LT(mean_geodesic, 12.0);
  EXPECT_GT(r2r_words / r2r, 24.0);
  EXPECT_LT(r2r_words / r2r, 34.0);
  // Three instructions of one path are different phrasings.
  EXPECT_GT(texts.size(), static_cast<size_t>(0.9 * (r2r + rxr)));
}

// Whether `text` (any case) contains a phrase of `options` up to its first
// placeholder ("stop next to {o}" -> "stop next to ").
bool SaysOneOf(const std::string& text, const std::vector<std::string>& options) {
  std::string lower = text;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string& o : options) {
    std::string head = o.substr(0, o.find('{'));
    for (char& c : head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!head.empty() && lower.find(head) != std::string::npos) return true;
  }
  return false;
}

// What an R2R-style instruction always says: how to leave the start room
// (start and goal are in different rooms) and where to stop; and what
// paths with turns say: turns, at doorways among them.
TEST(Episodes, InstructionsSayHowToLeaveWhereToStopAndWhereToTurn) {
  const Phrases& ph = GetPhrases();
  std::vector<std::string> turns = ph.turn;
  for (const auto* more : {&ph.slight_turn, &ph.turn_around, &ph.turn_at_door}) {
    turns.insert(turns.end(), more->begin(), more->end());
  }
  turns.push_back("turn left into");
  turns.push_back("turn right into");
  int r2r = 0, with_turn = 0, at_door = 0, rxr = 0;
  for (const HouseEpisodes& h : Houses()) {
    for (const PathDraft& d : h.paths.at(Split::kTrain)) {
      for (const Instruction& ins : d.instructions) {
        if (ins.style == Style::kRxr) {
          // Step by step: several sentences, the last of them the stop.
          ++rxr;
          EXPECT_GE(std::count(ins.text.begin(), ins.text.end(), '.'), 3) << ins.text;
          EXPECT_TRUE(SaysOneOf(ins.text, ph.rx_stop_at) || SaysOneOf(ins.text, ph.rx_stop_in))
              << ins.text;
          continue;
        }
        ++r2r;
        EXPECT_TRUE(SaysOneOf(ins.text, ph.exit_room)) << ins.text;
        EXPECT_TRUE(SaysOneOf(ins.text, ph.stop_at) || SaysOneOf(ins.text, ph.stop_in)) << ins.text;
        with_turn += SaysOneOf(ins.text, turns);
        at_door += SaysOneOf(ins.text, ph.turn_at_door);
      }
    }
  }
  ASSERT_GT(r2r, 0);
  ASSERT_GT(rxr, 0);
  // Paths between rooms bend: most instructions say a turn, some at a door.
  EXPECT_GT(with_turn, r2r / 2);
  EXPECT_GT(at_door, 0);
}

}  // namespace
}  // namespace budvln::env::gen
