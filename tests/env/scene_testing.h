// Scene equality for the scene file and scene pack tests: every field of
// env/scene.h compared, images level by level.
#pragma once

#include <gtest/gtest.h>

#include "env/scene.h"

namespace budvln::env::scene_testing {

inline void ExpectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.triangle_material, b.triangle_material);
  EXPECT_EQ(a.triangle_object, b.triangle_object);
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t i = 0; i < a.materials.size(); ++i) {
    EXPECT_EQ(a.materials[i].name, b.materials[i].name);
    EXPECT_EQ(a.materials[i].rgb, b.materials[i].rgb);
    EXPECT_EQ(a.materials[i].texture, b.materials[i].texture);
    EXPECT_EQ(a.materials[i].image, b.materials[i].image);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_EQ(a.images[i].name, b.images[i].name);
    EXPECT_EQ(a.images[i].wrap_u, b.images[i].wrap_u);
    EXPECT_EQ(a.images[i].wrap_v, b.images[i].wrap_v);
    ASSERT_EQ(a.images[i].levels.size(), b.images[i].levels.size());
    for (size_t k = 0; k < a.images[i].levels.size(); ++k) {
      EXPECT_EQ(a.images[i].levels[k].width, b.images[i].levels[k].width);
      EXPECT_EQ(a.images[i].levels[k].height, b.images[i].levels[k].height);
      EXPECT_EQ(a.images[i].levels[k].rgb, b.images[i].levels[k].rgb);
    }
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].instance_id, b.objects[i].instance_id);
    EXPECT_EQ(a.objects[i].category, b.objects[i].category);
    EXPECT_EQ(a.objects[i].color, b.objects[i].color);
    EXPECT_EQ(a.objects[i].room, b.objects[i].room);
    EXPECT_EQ(a.objects[i].bbox.min, b.objects[i].bbox.min);
    EXPECT_EQ(a.objects[i].bbox.max, b.objects[i].bbox.max);
  }
  ASSERT_EQ(a.rooms.size(), b.rooms.size());
  for (size_t i = 0; i < a.rooms.size(); ++i) {
    EXPECT_EQ(a.rooms[i].type, b.rooms[i].type);
    EXPECT_EQ(a.rooms[i].floor_polygon, b.rooms[i].floor_polygon);
    EXPECT_EQ(a.rooms[i].floor_y, b.rooms[i].floor_y);
    EXPECT_EQ(a.rooms[i].ceiling_y, b.rooms[i].ceiling_y);
    ASSERT_EQ(a.rooms[i].doors.size(), b.rooms[i].doors.size());
    for (size_t k = 0; k < a.rooms[i].doors.size(); ++k) {
      EXPECT_EQ(a.rooms[i].doors[k].center, b.rooms[i].doors[k].center);
      EXPECT_EQ(a.rooms[i].doors[k].width, b.rooms[i].doors[k].width);
      EXPECT_EQ(a.rooms[i].doors[k].to_room, b.rooms[i].doors[k].to_room);
    }
  }
  EXPECT_EQ(a.bounds.min, b.bounds.min);
  EXPECT_EQ(a.bounds.max, b.bounds.max);
}

}  // namespace budvln::env::scene_testing
