// The furniture and landmark catalogue of generated houses: every category is
// a handful of boxes with a named colour, built in a local frame and placed
// by furnish.h.
//
// Local frame: x across the piece in [-width/2, width/2], z from its back
// (z = 0, the side put against a wall) to its front (z = depth), y up from
// the floor.
//
// Thread safety: pure functions and immutable tables.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "env/scene.h"

namespace budvln::env::gen {

struct NamedColor {
  std::string name;  // the word used in instructions: "red", "blue", ...
  std::array<uint8_t, 3> rgb;
};

// One box of a piece, in the local frame, with its material.
struct Part {
  Aabb box;
  std::string material;  // material name; equal names have equal colours
  std::array<uint8_t, 3> rgb{};
  Texture texture = Texture::kPlain;
};

struct FurnitureModel {
  std::string category;  // "sofa", "coffee_table", ... (words joined by '_')
  std::string color;     // its colour name
  float width = 0, depth = 0, height = 0;
  std::vector<Part> parts;
};

// Every category the generator can build (at least 20).
const std::vector<std::string>& FurnitureCategories();

// The colours a category is drawn in.
const std::vector<NamedColor>& CategoryColors(const std::string& category);

// Builds a piece of `category` with random size and colour. Throws Error for
// an unknown category.
FurnitureModel BuildFurniture(const std::string& category, Rng* rng);

// True for pieces hung on a wall (paintings, mirrors): they take no floor.
bool IsWallMounted(const std::string& category);

}  // namespace budvln::env::gen
