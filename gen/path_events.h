// What a path looks like to someone walking it, as a list of events that the
// instruction grammar (instructions.h) turns into words:
//
//   kStart (room, initial turn) -> kTurn / kEnterRoom / kPassLandmark ... -> kStop
//
// The path is sampled every kSampleSpacing metres along the geodesic path;
// every event refers to the sample where it happens. A landmark event names
// an object only when it is
//   * identifiable: its colour + category is unique in its room, and
//   * visible (visibility.h) from the sample where it is mentioned, and
//   * within GenConfig::landmark_max_distance_m of that sample.
//
// Thread safety: pure functions; the Scene and Visibility are only read.
#pragma once

#include <cstdint>
#include <vector>

#include "env/scene.h"
#include "gen/gen_config.h"
#include "gen/paths.h"
#include "gen/visibility.h"

namespace budvln::env::gen {

inline constexpr double kSampleSpacing = 0.25;  // m along the path

struct PathEvent {
  enum Kind : uint8_t { kStart, kTurn, kEnterRoom, kPassLandmark, kStop };
  Kind kind = kStart;
  int32_t sample = 0;    // index into PathAnalysis::samples
  double turn = 0;       // kStart, kTurn: signed angle (radians, + is left)
  int32_t room = -1;     // kStart: start room; kEnterRoom: room entered; kStop: goal room
  int32_t object = -1;   // kPassLandmark, kStop, optionally kTurn: the landmark
  int32_t side = 0;      // where the landmark is: +1 left, -1 right, 0 ahead
  bool at_door = false;  // kTurn: the turn happens at a doorway
  // kEnterRoom into one of several rooms of a type: a landmark of the room
  // that tells it apart ("the bedroom with the blue bed"), and the sample it
  // is seen from; -1 when the room type is unique in the house.
  int32_t seen_from = -1;
  double salience = 0;  // kPassLandmark: larger is more worth naming
};

struct PathAnalysis {
  std::vector<Vec3f> samples;     // positions along the path
  std::vector<double> yaws;       // heading of travel at each sample
  std::vector<int32_t> rooms;     // room of each sample (doorways take the previous room)
  std::vector<PathEvent> events;  // in path order; kStart first, kStop last
  // More landmarks than the short style names (for the step-by-step style).
  std::vector<PathEvent> extra_landmarks;
};

// True when object `id`'s colour + category is unique in its room.
bool Identifiable(const Scene& scene, int32_t id);
// True when object `id`'s category is unique in its room.
bool CategoryUnique(const Scene& scene, int32_t id);

// True when no other room of the type of object `id`'s room holds an object
// of its colour + category (so it tells its room apart from the others).
bool UniqueAmongRoomsOfType(const Scene& scene, int32_t id);
// Number of rooms of the scene with the type of room `room`.
int RoomsOfType(const Scene& scene, int32_t room);

// Horizontal distance from p to the object's bounding box (0 inside it).
double DistanceToObject(const Scene& scene, int32_t id, const Vec3f& p);

PathAnalysis AnalyzePath(const Scene& scene, const Visibility& vis, const PathPlan& plan,
                         const GenConfig& config);

}  // namespace budvln::env::gen
