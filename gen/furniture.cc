#include "gen/furniture.h"

#include <functional>
#include <map>

#include "core/error.h"

namespace budvln::env::gen {
namespace {

using Rgb = std::array<uint8_t, 3>;

const NamedColor kRed{"red", {178, 34, 34}}, kBlue{"blue", {40, 70, 170}},
    kGreen{"green", {46, 125, 50}}, kYellow{"yellow", {230, 190, 40}},
    kWhite{"white", {235, 235, 230}}, kBlack{"black", {30, 30, 32}}, kBrown{"brown", {110, 70, 40}},
    kGrey{"grey", {128, 128, 130}}, kOrange{"orange", {225, 120, 30}},
    kPurple{"purple", {110, 50, 140}}, kPink{"pink", {230, 140, 170}},
    kBeige{"beige", {215, 195, 160}};

const Rgb kDarkWood{80, 55, 35}, kMetal{150, 150, 155}, kFoliage{50, 140, 60}, kScreen{15, 15, 20},
    kLinen{240, 236, 225}, kSteel{190, 190, 195};

struct Dim {
  float lo, hi;
};
float Draw(Dim d, Rng* rng) { return static_cast<float>(rng->Uniform(d.lo, d.hi)); }

// Builds the parts of one model; boxes are given as [x0, x1] x [y0, y1] x [z0, z1].
class Maker {
 public:
  Maker(FurnitureModel* m, const NamedColor& color) : m_(m) {
    m_->color = color.name;
    main_ = m_->category + "_" + color.name;
    rgb_ = color.rgb;
  }
  // A box in the piece's own colour.
  void Main(float x0, float x1, float y0, float y1, float z0, float z1) {
    Add(x0, x1, y0, y1, z0, z1, main_, rgb_);
  }
  void Add(float x0, float x1, float y0, float y1, float z0, float z1, const std::string& name,
           Rgb rgb) {
    Part p;
    p.box = Aabb{{x0, y0, z0}, {x1, y1, z1}};
    p.material = name;
    p.rgb = rgb;
    m_->parts.push_back(p);
  }
  // Four legs of a table-like piece under a top at height h.
  void Legs(float w, float d, float h, float t, const std::string& name, Rgb rgb) {
    const float x = w / 2;
    for (float sx : {-1.f, 1.f}) {
      for (float sz : {0.f, 1.f}) {
        const float cx = sx * (x - t / 2);
        const float cz = sz == 0 ? t / 2 : d - t / 2;
        Add(cx - t / 2, cx + t / 2, 0, h, cz - t / 2, cz + t / 2, name, rgb);
      }
    }
  }

 private:
  FurnitureModel* m_;
  std::string main_;
  Rgb rgb_;
};

using BuildFn = std::function<void(Rng*, FurnitureModel*, Maker*)>;

struct Category {
  std::vector<NamedColor> colors;
  BuildFn build;
};

constexpr float kLegThickness = 0.05f;

const std::map<std::string, Category>& Catalogue() {
  static const auto* table = new std::map<std::string, Category>{
      {"sofa",
       {{kRed, kBlue, kGreen, kGrey, kBeige, kBrown, kPurple, kOrange},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.8f, 2.3f}, r), m->depth = 0.9f, m->height = 0.85f;
          const float x = m->width / 2;
          k->Main(-x, x, 0, 0.45f, 0, m->depth);
          k->Main(-x, x, 0.45f, m->height, 0, 0.2f);
          k->Main(-x, -x + 0.18f, 0.45f, 0.65f, 0.2f, m->depth);
          k->Main(x - 0.18f, x, 0.45f, 0.65f, 0.2f, m->depth);
        }}},
      {"armchair",
       {{kRed, kBlue, kGreen, kGrey, kBeige, kBrown, kYellow, kPink},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.9f, m->depth = 0.85f, m->height = 0.9f;
          k->Main(-0.45f, 0.45f, 0, 0.45f, 0, 0.85f);
          k->Main(-0.45f, 0.45f, 0.45f, 0.9f, 0, 0.18f);
          k->Main(-0.45f, -0.3f, 0.45f, 0.65f, 0.18f, 0.85f);
          k->Main(0.3f, 0.45f, 0.45f, 0.65f, 0.18f, 0.85f);
        }}},
      {"coffee_table",
       {{kBrown, kBlack, kWhite, kGrey},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({0.9f, 1.2f}, r), m->depth = 0.6f, m->height = 0.45f;
          k->Main(-m->width / 2, m->width / 2, 0.38f, 0.45f, 0, 0.6f);
          k->Legs(m->width, 0.6f, 0.38f, kLegThickness, "wood_dark", kDarkWood);
        }}},
      {"tv",
       {{kBlack, kGrey, kWhite},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.3f, 1.7f}, r), m->depth = 0.45f, m->height = 1.3f;
          const float x = m->width / 2;
          k->Main(-x, x, 0, 0.5f, 0, 0.45f);
          k->Add(-x + 0.1f, x - 0.1f, 0.55f, 1.3f, 0.15f, 0.22f, "tv_screen", kScreen);
          k->Add(-0.1f, 0.1f, 0.5f, 0.55f, 0.12f, 0.25f, "metal_grey", kMetal);
        }}},
      {"bookshelf",
       {{kBrown, kWhite, kBlack, kGrey},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({0.9f, 1.4f}, r), m->depth = 0.35f, m->height = Draw({1.7f, 2.0f}, r);
          const float x = m->width / 2;
          k->Main(-x, x, 0, m->height, 0, 0.35f);
          // A float counter on purpose: every dataset depends on these sums.
          // NOLINTNEXTLINE(clang-analyzer-security.FloatLoopCounter)
          for (float y = 0.4f; y < m->height - 0.3f; y += 0.4f) {
            k->Add(-x + 0.05f, x - 0.05f, y, y + 0.25f, 0.35f, 0.37f, "books", {150, 60, 40});
          }
        }}},
      {"plant",
       {{kRed, kBlue, kWhite, kBlack, kYellow, kOrange, kGrey, kPurple},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          const float pot = Draw({0.35f, 0.45f}, r);
          m->width = m->depth = pot + 0.2f, m->height = Draw({1.0f, 1.5f}, r);
          const float x = m->width / 2, p = pot / 2;
          k->Main(-p, p, 0, 0.4f, x - p, x + p);
          k->Add(-x, x, 0.4f, m->height, 0, m->depth, "foliage_green", kFoliage);
        }}},
      {"lamp",
       {{kWhite, kYellow, kRed, kBlue, kGreen, kOrange, kBeige},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = m->depth = 0.45f, m->height = Draw({1.5f, 1.75f}, r);
          k->Add(-0.15f, 0.15f, 0, 0.05f, 0.075f, 0.375f, "metal_grey", kMetal);
          k->Add(-0.03f, 0.03f, 0.05f, m->height - 0.35f, 0.195f, 0.255f, "metal_grey", kMetal);
          k->Main(-0.225f, 0.225f, m->height - 0.35f, m->height, 0, 0.45f);
        }}},
      {"bed",
       {{kBlue, kWhite, kGrey, kGreen, kRed, kPink, kBeige, kPurple},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.4f, 1.8f}, r), m->depth = 2.05f, m->height = 1.0f;
          const float x = m->width / 2;
          k->Add(-x, x, 0, 0.3f, 0.08f, m->depth, "wood_dark", kDarkWood);
          k->Add(-x, x, 0, 1.0f, 0, 0.08f, "wood_dark", kDarkWood);
          k->Main(-x + 0.02f, x - 0.02f, 0.3f, 0.55f, 0.5f, m->depth - 0.02f);
          k->Add(-x + 0.1f, x - 0.1f, 0.3f, 0.62f, 0.1f, 0.5f, "pillow_white", kLinen);
        }}},
      {"nightstand",
       {{kBrown, kWhite, kBlack, kGrey},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.45f, m->depth = 0.4f, m->height = 0.55f;
          k->Main(-0.225f, 0.225f, 0, 0.55f, 0, 0.4f);
        }}},
      {"wardrobe",
       {{kBrown, kWhite, kBlack, kGrey, kBeige},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.0f, 1.6f}, r), m->depth = 0.6f, m->height = 2.0f;
          const float x = m->width / 2;
          k->Main(-x, x, 0, 2.0f, 0, 0.6f);
          k->Add(-0.02f, 0.02f, 0.1f, 1.9f, 0.6f, 0.62f, "metal_grey", kMetal);
        }}},
      {"dresser",
       {{kBrown, kWhite, kBlack, kBeige},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({0.9f, 1.3f}, r), m->depth = 0.5f, m->height = 0.85f;
          k->Main(-m->width / 2, m->width / 2, 0, 0.85f, 0, 0.5f);
        }}},
      {"desk",
       {{kBrown, kWhite, kBlack, kGrey},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.2f, 1.6f}, r), m->depth = 0.65f, m->height = 0.75f;
          const float x = m->width / 2;
          k->Main(-x, x, 0.7f, 0.75f, 0, 0.65f);
          k->Main(-x, -x + 0.45f, 0, 0.7f, 0, 0.6f);  // drawers
          k->Legs(m->width, 0.65f, 0.7f, kLegThickness, "metal_grey", kMetal);
        }}},
      {"chair",
       {{kBrown, kBlack, kWhite, kRed, kBlue, kGreen, kYellow},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.48f, m->depth = 0.5f, m->height = 0.95f;
          k->Main(-0.24f, 0.24f, 0.42f, 0.47f, 0, 0.5f);
          k->Main(-0.24f, 0.24f, 0.47f, 0.95f, 0, 0.05f);
          k->Legs(0.48f, 0.5f, 0.42f, 0.04f, "chair_legs", kDarkWood);
        }}},
      {"dining_table",
       {{kBrown, kWhite, kBlack, kGrey},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.4f, 1.9f}, r), m->depth = Draw({0.8f, 1.0f}, r), m->height = 0.76f;
          k->Main(-m->width / 2, m->width / 2, 0.71f, 0.76f, 0, m->depth);
          k->Legs(m->width, m->depth, 0.71f, 0.07f, "wood_dark", kDarkWood);
        }}},
      {"fridge",
       {{kWhite, kGrey, kBlack, kRed, kBlue},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({0.65f, 0.85f}, r), m->depth = 0.7f, m->height = Draw({1.7f, 1.95f}, r);
          const float x = m->width / 2;
          k->Main(-x, x, 0, m->height, 0, 0.7f);
          k->Add(x - 0.08f, x - 0.05f, 0.9f, 1.4f, 0.7f, 0.73f, "metal_grey", kMetal);
        }}},
      {"stove",
       {{kWhite, kBlack, kGrey},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.6f, m->depth = 0.62f, m->height = 0.92f;
          k->Main(-0.3f, 0.3f, 0, 0.9f, 0, 0.62f);
          k->Add(-0.28f, 0.28f, 0.9f, 0.92f, 0.02f, 0.6f, "stove_top", kScreen);
        }}},
      {"counter",
       {{kWhite, kGrey, kBlack, kBeige, kBlue, kGreen},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.2f, 2.4f}, r), m->depth = 0.62f, m->height = 0.92f;
          const float x = m->width / 2;
          k->Main(-x, x, 0, 0.88f, 0, 0.6f);
          k->Add(-x, x, 0.88f, 0.92f, 0, 0.62f, "worktop", {60, 60, 64});
        }}},
      {"sink",
       {{kWhite, kGrey, kBeige},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.6f, m->depth = 0.48f, m->height = 1.0f;
          k->Main(-0.3f, 0.3f, 0, 0.85f, 0, 0.48f);
          k->Add(-0.03f, 0.03f, 0.85f, 1.0f, 0.03f, 0.12f, "steel", kSteel);
        }}},
      {"toilet",
       {{kWhite, kBeige, kBlack},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.42f, m->depth = 0.68f, m->height = 0.8f;
          k->Main(-0.21f, 0.21f, 0, 0.8f, 0, 0.18f);
          k->Main(-0.19f, 0.19f, 0, 0.42f, 0.18f, 0.68f);
        }}},
      {"bathtub",
       {{kWhite, kBeige, kBlue},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.5f, 1.75f}, r), m->depth = 0.75f, m->height = 0.58f;
          k->Main(-m->width / 2, m->width / 2, 0, 0.58f, 0, 0.75f);
        }}},
      {"piano",
       {{kBlack, kBrown, kWhite},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 1.5f, m->depth = 0.62f, m->height = 1.25f;
          k->Main(-0.75f, 0.75f, 0, 1.25f, 0, 0.35f);
          k->Add(-0.7f, 0.7f, 0.68f, 0.75f, 0.35f, 0.6f, "piano_keys", kLinen);
          k->Main(-0.75f, -0.7f, 0, 0.75f, 0.35f, 0.62f);
          k->Main(0.7f, 0.75f, 0, 0.75f, 0.35f, 0.62f);
        }}},
      {"fireplace",
       {{kRed, kWhite, kGrey, kBrown},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 1.4f, m->depth = 0.4f, m->height = 1.1f;
          k->Main(-0.7f, 0.7f, 0, 1.1f, 0, 0.3f);
          k->Main(-0.75f, 0.75f, 1.0f, 1.1f, 0.3f, 0.4f);
          k->Add(-0.35f, 0.35f, 0.1f, 0.6f, 0.3f, 0.31f, "hearth", kScreen);
        }}},
      {"washing_machine",
       {{kWhite, kGrey},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.6f, m->depth = 0.6f, m->height = 0.85f;
          k->Main(-0.3f, 0.3f, 0, 0.85f, 0, 0.6f);
          k->Add(-0.18f, 0.18f, 0.3f, 0.66f, 0.6f, 0.62f, "tv_screen", kScreen);
        }}},
      {"bench",
       {{kBrown, kBlack, kWhite, kGreen, kBlue},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({1.0f, 1.4f}, r), m->depth = 0.4f, m->height = 0.45f;
          k->Main(-m->width / 2, m->width / 2, 0, 0.45f, 0, 0.4f);
        }}},
      {"cabinet",
       {{kBrown, kWhite, kBlack, kGrey, kBlue, kGreen},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({0.8f, 1.2f}, r), m->depth = 0.45f, m->height = Draw({0.8f, 1.1f}, r);
          k->Main(-m->width / 2, m->width / 2, 0, m->height, 0, 0.45f);
        }}},
      {"painting",
       {{kRed, kBlue, kGreen, kYellow, kOrange, kPurple, kPink},
        [](Rng* r, FurnitureModel* m, Maker* k) {
          m->width = Draw({0.7f, 1.2f}, r), m->depth = 0.04f, m->height = 1.8f;
          k->Add(-m->width / 2, m->width / 2, 1.15f, 1.8f, 0, 0.03f, "frame_dark", kDarkWood);
          k->Main(-m->width / 2 + 0.05f, m->width / 2 - 0.05f, 1.2f, 1.75f, 0.03f, 0.04f);
        }}},
      {"mirror",
       {{kWhite, kBlack, kBrown},
        [](Rng*, FurnitureModel* m, Maker* k) {
          m->width = 0.6f, m->depth = 0.04f, m->height = 1.9f;
          k->Main(-0.3f, 0.3f, 1.1f, 1.9f, 0, 0.02f);
          k->Add(-0.26f, 0.26f, 1.14f, 1.86f, 0.02f, 0.04f, "mirror_glass", {200, 215, 225});
        }}},
  };
  return *table;
}

}  // namespace

const std::vector<std::string>& FurnitureCategories() {
  static const auto* names = [] {
    auto* v = new std::vector<std::string>;
    for (const auto& [name, unused] : Catalogue()) v->push_back(name);
    return v;
  }();
  return *names;
}

const std::vector<NamedColor>& CategoryColors(const std::string& category) {
  auto it = Catalogue().find(category);
  if (it == Catalogue().end()) Fail("furniture: unknown category '{}'", category);
  return it->second.colors;
}

FurnitureModel BuildFurniture(const std::string& category, Rng* rng) {
  auto it = Catalogue().find(category);
  if (it == Catalogue().end()) Fail("furniture: unknown category '{}'", category);
  const Category& c = it->second;
  FurnitureModel m;
  m.category = category;
  Maker maker(&m, c.colors[rng->UniformInt(c.colors.size())]);
  c.build(rng, &m, &maker);
  return m;
}

bool IsWallMounted(const std::string& category) {
  return category == "painting" || category == "mirror";
}

}  // namespace budvln::env::gen
