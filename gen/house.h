// A generated house: layout (house_layout.h), materials per room type,
// furniture (furnish.h), built with SceneBuilder into a Scene, and its
// navmesh, verified so that the floor is one island reaching every room.
//
//   seed --> MakeLayout --> Furnish --> SceneBuilder --> NavMesh::Build --> Verify
//              ^                                                              |
//              +------------------ next attempt (new stream) <---- rejected --+
//
// Thread safety: GenerateHouse is a pure function of its arguments and may
// run on many threads at once (each call owns everything it builds).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "env/env_config.h"
#include "env/navmesh.h"
#include "env/scene.h"
#include "gen/gen_config.h"
#include "gen/house_layout.h"

namespace budvln::env::gen {

// Floor-level navmesh islands lie below this height above the floor (m);
// higher islands are tops of furniture, which the agent never reaches.
inline constexpr float kFloorIslandMaxHeight = 0.3f;

struct House {
  Scene scene;
  std::shared_ptr<const NavMesh> navmesh;
  HouseLayout layout;
  int32_t floor_island = kNoIsland;  // the island every episode lives on
  int32_t attempts = 0;              // layouts drawn until one passed
};

// "gen/house_007": the scene id of house `index` (the dataset's scene_id is
// SceneId(i) + "/" + basename + ".glb", see generate.h).
std::string SceneId(int index);
// "house_007".
std::string SceneName(int index);

// Generates house `index` of a dataset from `seed`. Throws Error when no
// layout passes verification within config.max_house_attempts.
House GenerateHouse(int index, uint64_t seed, const GenConfig& config,
                    const NavMeshConfig& nav_config);

// Why a house fails verification, or "" when it passes: the floor must be a
// single navmesh island (all other islands are furniture tops) and every
// room must contain part of it.
std::string VerifyHouse(const Scene& scene, const std::shared_ptr<const NavMesh>& mesh,
                        int32_t* floor_island);

// The room whose floor polygon contains p (in the XZ plane), or -1 (inside
// a wall or a doorway, or outside).
int32_t RoomAt(const Scene& scene, const Vec3f& p);
// The room whose floor polygon is nearest to p (0 distance when inside).
int32_t NearestRoom(const Scene& scene, const Vec3f& p);

}  // namespace budvln::env::gen
