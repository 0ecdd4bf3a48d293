#include "gen/path_events.h"

#include <algorithm>
#include <cmath>

#include "env/motion.h"
#include "gen/house.h"

namespace budvln::env::gen {
namespace {

// Path vertices closer than this are one corner (a string-pulled path cuts
// an eroded corner with two vertices).
constexpr double kCornerMerge = 0.6;
constexpr double kMinTurn = 0.5236;        // 30 degrees: smaller bends are not turns
constexpr double kDoorTurnDistance = 1.2;  // a turn this close to a door is "at the doorway"
constexpr double kAheadAngle = 0.4363;  // 25 degrees: a landmark this close to the heading is ahead
// A room must hold the path this many samples to count as entered.
constexpr int kMinRoomSamples = 4;
// Landmarks whose closest approach is this close to the end are left to the stop.
constexpr int kEndSamples = 4;
constexpr int kExtraPerRoom = 2;

double Yaw(const Vec3f& a, const Vec3f& b) { return std::atan2(-(b[0] - a[0]), -(b[2] - a[2])); }

double HDist(const Vec3f& a, const Vec3f& b) { return std::hypot(a[0] - b[0], a[2] - b[2]); }

int32_t SideOf(const Scene& scene, int32_t id, const Vec3f& p, double yaw) {
  const Aabb& b = scene.objects[id].bbox;
  const double vx = (b.min[0] + b.max[0]) / 2 - p[0], vz = (b.min[2] + b.max[2]) / 2 - p[2];
  const double rel = WrapAngle(std::atan2(-vx, -vz) - yaw);
  if (std::abs(rel) < kAheadAngle) return 0;
  return rel > 0 ? 1 : -1;
}

double Volume(const Aabb& b) {
  return (b.max[0] - b.min[0]) * (b.max[1] - b.min[1]) * (b.max[2] - b.min[2]);
}

void Sample(const PathPlan& plan, PathAnalysis* a) {
  const auto& path = plan.geodesic_path;
  a->samples.push_back(path.front());
  a->yaws.push_back(path.size() > 1 ? Yaw(path[0], path[1]) : plan.start_yaw);
  double carry = 0;  // distance walked since the last sample
  for (size_t i = 1; i < path.size(); ++i) {
    const double len = HDist(path[i - 1], path[i]);
    if (len <= 0) continue;
    const double yaw = Yaw(path[i - 1], path[i]);
    double t = kSampleSpacing - carry;
    // A float counter on purpose: every dataset depends on these sums.
    // NOLINTNEXTLINE(clang-analyzer-security.FloatLoopCounter)
    for (; t <= len; t += kSampleSpacing) {
      const double f = t / len;
      a->samples.push_back(
          {static_cast<float>(path[i - 1][0] + f * (path[i][0] - path[i - 1][0])),
           static_cast<float>(path[i - 1][1] + f * (path[i][1] - path[i - 1][1])),
           static_cast<float>(path[i - 1][2] + f * (path[i][2] - path[i - 1][2]))});
      a->yaws.push_back(yaw);
    }
    carry = len - (t - kSampleSpacing);
  }
  if (HDist(a->samples.back(), path.back()) > 1e-3) {
    a->samples.push_back(path.back());
    a->yaws.push_back(a->yaws.back());
  }
}

int32_t NearestSample(const PathAnalysis& a, const Vec3f& p) {
  int32_t best = 0;
  for (size_t i = 1; i < a.samples.size(); ++i) {
    if (HDist(a.samples[i], p) < HDist(a.samples[best], p)) best = static_cast<int32_t>(i);
  }
  return best;
}

bool NearDoor(const Scene& scene, const Vec3f& p) {
  for (const Room& r : scene.rooms) {
    for (const Door& d : r.doors) {
      if (HDist(d.center, p) < kDoorTurnDistance) return true;
    }
  }
  return false;
}

}  // namespace

bool Identifiable(const Scene& scene, int32_t id) {
  const SceneObject& o = scene.objects[id];
  for (const SceneObject& x : scene.objects) {
    if (x.instance_id != id && x.room == o.room && x.category == o.category && x.color == o.color) {
      return false;
    }
  }
  return true;
}

bool CategoryUnique(const Scene& scene, int32_t id) {
  const SceneObject& o = scene.objects[id];
  for (const SceneObject& x : scene.objects) {
    if (x.instance_id != id && x.room == o.room && x.category == o.category) return false;
  }
  return true;
}

bool UniqueAmongRoomsOfType(const Scene& scene, int32_t id) {
  const SceneObject& o = scene.objects[id];
  const std::string& type = scene.rooms[o.room].type;
  for (const SceneObject& x : scene.objects) {
    if (x.instance_id != id && x.room >= 0 && scene.rooms[x.room].type == type &&
        x.category == o.category && x.color == o.color) {
      return false;
    }
  }
  return true;
}

int RoomsOfType(const Scene& scene, int32_t room) {
  int n = 0;
  for (const Room& r : scene.rooms) n += r.type == scene.rooms[room].type ? 1 : 0;
  return n;
}

double DistanceToObject(const Scene& scene, int32_t id, const Vec3f& p) {
  const Aabb& b = scene.objects[id].bbox;
  const double dx = std::max({b.min[0] - p[0], 0.f, p[0] - b.max[0]});
  const double dz = std::max({b.min[2] - p[2], 0.f, p[2] - b.max[2]});
  return std::hypot(dx, dz);
}

PathAnalysis AnalyzePath(const Scene& scene, const Visibility& vis, const PathPlan& plan,
                         const GenConfig& config) {
  PathAnalysis a;
  Sample(plan, &a);
  const int32_t n = static_cast<int32_t>(a.samples.size());
  int32_t room = NearestRoom(scene, a.samples[0]);
  for (const Vec3f& s : a.samples) {
    const int32_t r = RoomAt(scene, s);
    if (r >= 0) room = r;
    a.rooms.push_back(room);
  }

  // Start, turns and room entries, then sorted by sample.
  PathEvent start;
  start.kind = PathEvent::kStart;
  start.room = a.rooms[0];
  start.turn = WrapAngle(a.yaws[0] - plan.start_yaw);
  std::vector<PathEvent> events;

  const auto& path = plan.geodesic_path;
  for (size_t i = 1; i + 1 < path.size();) {
    size_t j = i;  // the corner is vertices i..j
    while (j + 2 < path.size() && HDist(path[j], path[j + 1]) < kCornerMerge) ++j;
    const double turn = WrapAngle(Yaw(path[j], path[j + 1]) - Yaw(path[i - 1], path[i]));
    if (std::abs(turn) >= kMinTurn) {
      PathEvent e;
      e.kind = PathEvent::kTurn;
      e.sample = NearestSample(a, path[i]);
      e.turn = turn;
      e.at_door = NearDoor(scene, path[i]);
      if (e.sample > 0 && e.sample < n - 1) events.push_back(e);
    }
    i = j + 1;
  }
  for (int32_t i = 1; i < n; ++i) {
    if (a.rooms[i] == a.rooms[i - 1]) continue;
    int32_t stay = 0;
    while (i + stay < n && a.rooms[i + stay] == a.rooms[i]) ++stay;
    if (stay < kMinRoomSamples && i + stay < n) continue;
    PathEvent e;
    e.kind = PathEvent::kEnterRoom;
    e.sample = i;
    e.room = a.rooms[i];
    if (RoomsOfType(scene, e.room) > 1) {
      // The largest identifiable object of the room seen while entering it.
      double best_volume = 0;
      for (const SceneObject& o : scene.objects) {
        if (o.room != e.room || !Identifiable(scene, o.instance_id)) continue;
        if (Volume(o.bbox) <= best_volume || !UniqueAmongRoomsOfType(scene, o.instance_id)) {
          continue;
        }
        for (int32_t k = i; k < std::min(n, i + stay); ++k) {
          if (DistanceToObject(scene, o.instance_id, a.samples[k]) > config.landmark_max_distance_m)
            continue;
          if (!vis.Visible(a.samples[k], o.instance_id)) continue;
          best_volume = Volume(o.bbox), e.object = o.instance_id, e.seen_from = k;
          break;
        }
      }
    }
    events.push_back(e);
  }

  // Stop landmark: the nearest identifiable object of the goal room that is
  // visible from the goal.
  PathEvent stop;
  stop.kind = PathEvent::kStop;
  stop.sample = n - 1;
  stop.room = a.rooms[n - 1];
  double best = config.stop_landmark_max_distance_m;
  for (const SceneObject& o : scene.objects) {
    if (o.room != stop.room || !Identifiable(scene, o.instance_id)) continue;
    const double d = DistanceToObject(scene, o.instance_id, a.samples[n - 1]);
    if (d < best && vis.Visible(a.samples[n - 1], o.instance_id)) {
      best = d, stop.object = o.instance_id;
    }
  }

  // Landmarks passed: per object, the closest sample of the path in its room.
  std::vector<PathEvent> candidates;
  for (const SceneObject& o : scene.objects) {
    if (o.instance_id == stop.object || !Identifiable(scene, o.instance_id)) continue;
    int32_t at = -1;
    double dmin = config.landmark_max_distance_m;
    for (int32_t i = 0; i < n - kEndSamples; ++i) {
      if (a.rooms[i] != o.room) continue;
      const double d = DistanceToObject(scene, o.instance_id, a.samples[i]);
      if (d < dmin) dmin = d, at = i;
    }
    if (at < 0 || !vis.Visible(a.samples[at], o.instance_id)) continue;
    PathEvent e;
    e.kind = PathEvent::kPassLandmark;
    e.sample = at;
    e.object = o.instance_id;
    e.room = o.room;
    e.side = SideOf(scene, o.instance_id, a.samples[at], a.yaws[at]);
    e.salience = std::cbrt(Volume(o.bbox)) / (1.0 + dmin);
    candidates.push_back(e);
  }
  // The most salient landmark of each room the path crosses goes into the
  // events; the next ones are extras.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const PathEvent& x, const PathEvent& y) { return x.salience > y.salience; });
  std::vector<int32_t> used_rooms;
  std::vector<int> extras_per_room(scene.rooms.size(), 0);
  for (const PathEvent& e : candidates) {
    if (std::find(used_rooms.begin(), used_rooms.end(), e.room) == used_rooms.end()) {
      used_rooms.push_back(e.room);
      events.push_back(e);
    } else if (extras_per_room[e.room] < kExtraPerRoom) {
      ++extras_per_room[e.room];
      a.extra_landmarks.push_back(e);
    }
  }
  auto by_sample = [](const PathEvent& x, const PathEvent& y) { return x.sample < y.sample; };
  std::stable_sort(events.begin(), events.end(), by_sample);
  std::stable_sort(a.extra_landmarks.begin(), a.extra_landmarks.end(), by_sample);

  // What the agent faces at the start, for the step-by-step style.
  double start_best = config.landmark_max_distance_m;
  for (const SceneObject& o : scene.objects) {
    if (o.room != start.room || !Identifiable(scene, o.instance_id)) continue;
    const double d = DistanceToObject(scene, o.instance_id, a.samples[0]);
    if (d < start_best && vis.Visible(a.samples[0], o.instance_id)) {
      start_best = d, start.object = o.instance_id;
    }
  }
  if (start.object >= 0) start.side = SideOf(scene, start.object, a.samples[0], plan.start_yaw);

  a.events.push_back(start);
  a.events.insert(a.events.end(), events.begin(), events.end());
  a.events.push_back(stop);
  return a;
}

}  // namespace budvln::env::gen
