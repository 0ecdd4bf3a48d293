#include "gen/house.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "core/error.h"
#include "env/navmesh.h"
#include "env/sample_scenes.h"
#include "gen/furniture.h"

namespace budvln::env::gen {
namespace {

constexpr uint64_t kSeed = 7;
constexpr int kHouses = 12;

TEST(House, HousesPassVerificationAndHaveTypedFurnishedRooms) {
  const GenConfig config;
  std::set<std::string> room_types, categories;
  int attempts = 0;
  for (int i = 0; i < kHouses; ++i) {
    const House h = GenerateHouse(i, kSeed, config, NavMeshConfig{});
    attempts += h.attempts;
    EXPECT_GE(static_cast<int>(h.scene.rooms.size()), config.min_rooms);
    EXPECT_LE(static_cast<int>(h.scene.rooms.size()), config.max_rooms);
    EXPECT_EQ(h.scene.id, SceneId(i));
    EXPECT_EQ(h.scene.rooms[0].type, "hallway");
    int32_t island = kNoIsland;
    EXPECT_EQ(VerifyHouse(h.scene, h.navmesh, &island), "");
    EXPECT_EQ(island, h.floor_island);
    for (const Room& r : h.scene.rooms) room_types.insert(r.type);
    for (const SceneObject& o : h.scene.objects) {
      categories.insert(o.category);
      EXPECT_GE(o.room, 0);
      // Every object stands inside (or on the walls of) its room.
      const Vec3f c{(o.bbox.min[0] + o.bbox.max[0]) / 2, 0, (o.bbox.min[2] + o.bbox.max[2]) / 2};
      EXPECT_EQ(NearestRoom(h.scene, c), o.room) << o.category;
    }
  }
  for (const char* t :
       {"hallway", "living_room", "kitchen", "bedroom", "bathroom", "dining_room", "office"}) {
    EXPECT_TRUE(room_types.count(t)) << t;
  }
  EXPECT_GE(categories.size(), 20u);
  RecordProperty("attempts", attempts);
  EXPECT_LT(attempts, 3 * kHouses) << "most layouts should pass verification";
}

TEST(House, SameSeedSameHouse) {
  const House a = GenerateHouse(3, kSeed, GenConfig{}, NavMeshConfig{});
  const House b = GenerateHouse(3, kSeed, GenConfig{}, NavMeshConfig{});
  EXPECT_EQ(a.scene.vertices, b.scene.vertices);
  EXPECT_EQ(a.scene.triangle_material, b.scene.triangle_material);
  EXPECT_EQ(a.navmesh->key(), b.navmesh->key());
  const House c = GenerateHouse(4, kSeed, GenConfig{}, NavMeshConfig{});
  EXPECT_NE(a.scene.vertices, c.scene.vertices);
}

TEST(House, VerificationNamesWhatIsWrong) {
  NavMeshConfig nav;
  int32_t island = kNoIsland;
  const Scene open = TwoRooms(4.f, 1.f);
  EXPECT_EQ(VerifyHouse(open, NavMesh::Build(open, nav), &island), "");
  EXPECT_NE(island, kNoIsland);
  // A door narrower than the agent: the second room is an island of its own
  // at floor height.
  const Scene closed = TwoRooms(4.f, 0.15f);
  island = kNoIsland;
  const std::string why = VerifyHouse(closed, NavMesh::Build(closed, nav), &island);
  EXPECT_NE(why.find("floor pocket"), std::string::npos) << why;
  EXPECT_EQ(island, kNoIsland) << "a rejected house sets no floor island";
}

// Doors are 0.9-1.1 m wide; an agent of radius 0.42 m fits through some of
// them only (walls and furniture clearances are eroded by the radius too), so
// most houses need more than one layout; up to 0.38 m none of the first 12 do.
NavMeshConfig WideAgent() {
  NavMeshConfig nav;
  nav.agent_radius_m = 0.42;
  return nav;
}

TEST(House, RejectedLayoutsAreDrawnAgainUntilOnePasses) {
  const GenConfig config;
  int index = -1;
  House first;
  // A house whose first layout passes with the default agent but not with a
  // wider one.
  for (int i = 0; i < 40 && index < 0; ++i) {
    House h = GenerateHouse(i, kSeed, config, WideAgent());
    if (h.attempts > 1 && GenerateHouse(i, kSeed, config, NavMeshConfig{}).attempts == 1) {
      index = i, first = std::move(h);
    }
  }
  ASSERT_GE(index, 0) << "no house needed a second layout with a 0.42 m agent only";
  int32_t island = kNoIsland;
  EXPECT_EQ(VerifyHouse(first.scene, first.navmesh, &island), "");
  EXPECT_EQ(island, first.floor_island);
  // The retry is part of the seeded stream: the same house again.
  const House again = GenerateHouse(index, kSeed, config, WideAgent());
  EXPECT_EQ(again.attempts, first.attempts);
  EXPECT_EQ(again.scene.vertices, first.scene.vertices);
  // And it differs from the first layout drawn (the default agent's, which
  // passed at once).
  const House narrow = GenerateHouse(index, kSeed, config, NavMeshConfig{});
  ASSERT_EQ(narrow.attempts, 1);
  EXPECT_NE(narrow.scene.vertices, first.scene.vertices);
  // Too few attempts allowed: an Error naming the setting and the last reason.
  GenConfig few = config;
  few.max_house_attempts = first.attempts - 1;
  try {
    GenerateHouse(index, kSeed, few, WideAgent());
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("gen.max_house_attempts"), std::string::npos) << msg;
    EXPECT_NE(msg.find("last: "), std::string::npos) << msg;
  }
}

TEST(Furniture, CatalogueHasTwentyCategoriesWithColours) {
  EXPECT_GE(FurnitureCategories().size(), 20u);
  Rng rng(1);
  for (const std::string& c : FurnitureCategories()) {
    const FurnitureModel m = BuildFurniture(c, &rng);
    EXPECT_FALSE(m.parts.empty()) << c;
    EXPECT_FALSE(m.color.empty()) << c;
    for (const Part& p : m.parts) {
      for (int k = 0; k < 3; ++k) EXPECT_LT(p.box.min[k], p.box.max[k]) << c;
      EXPECT_GE(p.box.min[2], -1e-4f) << c << ": parts start at the back (z = 0)";
    }
  }
  EXPECT_THROW(BuildFurniture("spaceship", &rng), Error);
}

}  // namespace
}  // namespace budvln::env::gen
