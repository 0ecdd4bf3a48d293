// What foreign scenes' surfaces carry (scene.h, shading.h): base-colour
// images with their mip levels, vertex colours and vertex normals, drawn
// alike by both backends; then habitat's textured chair (a Replica object
// with an embedded JPEG) when BUDVLN_REAL_DATA names habitat-sim's test
// data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "env/render/camera.h"
#include "env/render/demo_house.h"
#include "env/render/shading.h"
#include "env/render/texture_bake.h"
#include "env/scene_io.h"
#include "env/scene_texture.h"
#include "render_testing.h"

namespace budvln::env {
namespace {

using render_testing::Config;
using render_testing::RenderOne;

// Tolerance of the backend agreement test (backend_agreement_test.cc).
constexpr double kMaxMeanRgbDiff = 1.0;

MipLevel Level(int w, int h, const std::vector<std::array<uint8_t, 3>>& texels) {
  MipLevel l;
  l.width = w;
  l.height = h;
  for (const auto& t : texels) l.rgb.insert(l.rgb.end(), t.begin(), t.end());
  return l;
}

// A w x h image whose texel (x, y) is colour(x, y).
template <typename F>
MipLevel Image(int w, int h, F colour) {
  std::vector<std::array<uint8_t, 3>> texels;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) texels.push_back(colour(x, y));
  }
  return Level(w, h, texels);
}

float EyeHeight() { return MakeCamera(Pose{}, Config(kBackendEmbree, 64, 64)).origin[1]; }

// A wall facing +Z at z = -1 that exactly fills a 90-degree square view from
// the origin (x and y within 1 m of the eye), uv (0, 0) at its top left and
// (1, 1) at its bottom right; its material is `rgb` or, if given, `image`.
Scene ViewFillingWall(std::array<uint8_t, 3> rgb, const TextureImage* image) {
  const float y = EyeHeight();
  Scene s;
  s.id = "test/view_filling_wall";
  s.vertices = {
      {-1.f, y - 1.f, -1.f}, {1.f, y - 1.f, -1.f}, {1.f, y + 1.f, -1.f}, {-1.f, y + 1.f, -1.f}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};  // counter-clockwise seen from +Z
  s.triangle_material = {0, 0};
  s.triangle_object = {-1, -1};
  Material m{"wall", rgb, Texture::kPlain, -1};
  if (image != nullptr) {
    s.images.push_back(*image);
    m.image = 0;
    s.uvs = {{0.f, 1.f}, {1.f, 1.f}, {1.f, 0.f}, {0.f, 0.f}};
  }
  s.materials = {m};
  s.bounds = {{-1.f, y - 1.f, -1.f}, {1.f, y + 1.f, -1.f}};
  return s;
}

struct Pair {
  render_testing::Frame embree, osmesa;
};

Pair RenderBoth(const Scene& scene, int size, const Pose& pose = Pose{}) {
  auto shared = render_testing::Share(scene);
  auto a = MakeRenderer(Config(kBackendEmbree, size, size), shared);
  auto b = MakeRenderer(Config(kBackendOsmesa, size, size), shared);
  return {RenderOne(a.get(), pose), RenderOne(b.get(), pose)};
}

const uint8_t* Pixel(const render_testing::Frame& f, int size, int x, int y) {
  return f.rgb.data() + (static_cast<size_t>(y) * size + x) * 3;
}

TEST(TextureTest, MipLevelsAverageInLinearLightAndTheFactorIsBakedIn) {
  // A 2x2 checkerboard: one level below it, the mean of black and white in
  // linear light (sRGB 188), not the mean of the encoded bytes (128).
  const MipLevel checker = Image(2, 2, [](int x, int y) {
    const uint8_t v = (x + y) % 2 == 0 ? 255 : 0;
    return std::array<uint8_t, 3>{v, v, v};
  });
  const TextureImage t = MakeTexture(checker, {1, 1, 1}, Wrap::kRepeat, Wrap::kClamp, "checker");
  ASSERT_EQ(t.levels.size(), 2u);
  EXPECT_EQ(t.levels[0].rgb, checker.rgb);
  ASSERT_EQ(t.levels[1].width, 1);
  EXPECT_EQ(t.levels[1].rgb, (std::vector<uint8_t>{188, 188, 188}));
  EXPECT_EQ(t.wrap_v, Wrap::kClamp);
  // The linear factor multiplies linear light: white x 0.5 is sRGB 188 too.
  const TextureImage half = MakeTexture(Image(1, 1,
                                              [](int, int) {
                                                return std::array<uint8_t, 3>{255, 255, 0};
                                              }),
                                        {0.5, 1.0, 1.0}, Wrap::kRepeat, Wrap::kRepeat, "half");
  EXPECT_EQ(half.levels[0].rgb, (std::vector<uint8_t>{188, 255, 0}));
  // Odd sizes halve rounding down, down to 1x1: 5x3 -> 2x1 -> 1x1.
  const TextureImage odd =
      MakeTexture(Image(5, 3,
                        [](int x, int) {
                          return std::array<uint8_t, 3>{static_cast<uint8_t>(50 * x), 0, 0};
                        }),
                  {1, 1, 1}, Wrap::kRepeat, Wrap::kRepeat, "odd");
  ASSERT_EQ(odd.levels.size(), 3u);
  EXPECT_EQ(odd.levels[1].width, 2);
  EXPECT_EQ(odd.levels[1].height, 1);
  EXPECT_EQ(odd.levels[2].width, 1);
}

TEST(TextureTest, WrapModesAndBilinearSamplingFollowGl) {
  EXPECT_EQ(shading::WrapTexel(-1, 4, Wrap::kRepeat), 3);
  EXPECT_EQ(shading::WrapTexel(5, 4, Wrap::kRepeat), 1);
  EXPECT_EQ(shading::WrapTexel(-1, 4, Wrap::kClamp), 0);
  EXPECT_EQ(shading::WrapTexel(9, 4, Wrap::kClamp), 3);
  EXPECT_EQ(shading::WrapTexel(4, 4, Wrap::kMirror), 3);
  EXPECT_EQ(shading::WrapTexel(-1, 4, Wrap::kMirror), 0);
  EXPECT_EQ(WrapOfGl(33071), Wrap::kClamp);
  EXPECT_EQ(WrapOfGl(33648), Wrap::kMirror);
  EXPECT_EQ(WrapOfGl(10497), Wrap::kRepeat);
  // Two texels, black and white: texel centres read exactly, half way
  // between them the mean of the bytes (filtering is in encoded values).
  const MipLevel two = Level(2, 1, {{0, 0, 0}, {255, 255, 255}});
  float out[3];
  shading::SampleLevel(two, Wrap::kClamp, Wrap::kClamp, 0.25f, 0.5f, out);
  EXPECT_FLOAT_EQ(out[0], 0.f);
  shading::SampleLevel(two, Wrap::kClamp, Wrap::kClamp, 0.75f, 0.5f, out);
  EXPECT_FLOAT_EQ(out[0], 1.f);
  shading::SampleLevel(two, Wrap::kClamp, Wrap::kClamp, 0.5f, 0.5f, out);
  EXPECT_FLOAT_EQ(out[0], 0.5f);
  // Repeat wraps u = 1.25 onto 0.25; clamp holds it at the last texel.
  shading::SampleLevel(two, Wrap::kRepeat, Wrap::kClamp, 1.25f, 0.5f, out);
  EXPECT_FLOAT_EQ(out[0], 0.f);
  shading::SampleLevel(two, Wrap::kClamp, Wrap::kClamp, 1.25f, 0.5f, out);
  EXPECT_FLOAT_EQ(out[0], 1.f);
}

TEST(TextureTest, TheMipLevelIsTheLog2OfThePixelsFootprintInTexels) {
  // 256 texels per metre seen 1 m away, a pixel 1/32 rad wide, head on: a
  // footprint of 8 texels, level 3.
  EXPECT_FLOAT_EQ(shading::ImageLod(256.f, 1.f, 1.f / 32, 1.f, 10), 3.f);
  EXPECT_FLOAT_EQ(shading::ImageLod(256.f, 2.f, 1.f / 32, 1.f, 10), 4.f) << "twice as far";
  EXPECT_FLOAT_EQ(shading::ImageLod(256.f, 1.f, 1.f / 32, 0.5f, 10), 4.f) << "at 60 degrees";
  EXPECT_FLOAT_EQ(shading::ImageLod(256.f, 1.f, 1.f / 32, 1.f, 3), 2.f) << "the last level";
  EXPECT_FLOAT_EQ(shading::ImageLod(16.f, 1.f, 1.f / 32, 1.f, 10), 0.f) << "magnified: level 0";
  // A grazing view's footprint is bounded by kMinFootprintCos.
  EXPECT_FLOAT_EQ(shading::ImageLod(256.f, 1.f, 1.f / 32, 1e-6f, 20),
                  std::log2(8.f / shading::kMinFootprintCos));
}

TEST(TextureTest, WrapModesAgreeBetweenTheBackendsOutsideTheUnitSquare) {
  // The quadrant image over uvs from -1 to 2: repeated, clamped or
  // mirrored, as GL's sampler does it and as shading.h does.
  const MipLevel quadrants = Image(32, 32, [](int x, int y) {
    return std::array<uint8_t, 3>{static_cast<uint8_t>(x < 16 ? 230 : 20),
                                  static_cast<uint8_t>(y < 16 ? 230 : 20), 90};
  });
  std::vector<double> centres;
  for (Wrap wrap : {Wrap::kRepeat, Wrap::kClamp, Wrap::kMirror}) {
    const TextureImage image = MakeTexture(quadrants, {1, 1, 1}, wrap, wrap, "wrapped");
    Scene wall = ViewFillingWall({128, 128, 128}, &image);
    wall.uvs = {{-1.f, 2.f}, {2.f, 2.f}, {2.f, -1.f}, {-1.f, -1.f}};
    const Pair p = RenderBoth(wall, 96);
    const double diff = render_testing::MeanAbsDiff(p.embree.rgb, p.osmesa.rgb);
    std::printf("wrap %d: mean |rgb diff| %.3f\n", static_cast<int>(wrap), diff);
    EXPECT_LT(diff, kMaxMeanRgbDiff) << "wrap " << static_cast<int>(wrap);
    // Pixel column 24 reads u = -0.23: repeat takes it to 0.77 (the right
    // half: red low), clamp to the first texel (red high), mirror to 0.23
    // (the left half: red high); column 4 reads u = -0.86: repeat 0.14
    // (high), clamp high, mirror 0.86 (low).
    centres.push_back(Pixel(p.embree, 96, 24, 48)[0]);
    centres.push_back(Pixel(p.embree, 96, 4, 48)[0]);
  }
  std::printf(
      "red at u = -0.23 / -0.86: repeat %.0f / %.0f, clamp %.0f / %.0f, mirror %.0f / %.0f\n",
      centres[0], centres[1], centres[2], centres[3], centres[4], centres[5]);
  EXPECT_LT(centres[0], 40) << "repeat";
  EXPECT_GT(centres[1], 90) << "repeat";
  EXPECT_GT(centres[2], 90) << "clamp";
  EXPECT_GT(centres[3], 90) << "clamp";
  EXPECT_GT(centres[4], 90) << "mirror";
  EXPECT_LT(centres[5], 40) << "mirror";
}

TEST(TextureTest, BothBackendsPutTheImageWhereItsUvsSay) {
  // Quadrants: red top left, green top right, blue bottom left, white.
  const TextureImage quadrants =
      MakeTexture(Image(64, 64,
                        [](int x, int y) {
                          if (y < 32)
                            return x < 32 ? std::array<uint8_t, 3>{220, 20, 20}
                                          : std::array<uint8_t, 3>{20, 220, 20};
                          return x < 32 ? std::array<uint8_t, 3>{20, 20, 220}
                                        : std::array<uint8_t, 3>{230, 230, 230};
                        }),
                  {1, 1, 1}, Wrap::kRepeat, Wrap::kRepeat, "quadrants");
  const Scene wall = ViewFillingWall({128, 128, 128}, &quadrants);
  for (int size : {64, 224}) {
    const Pair p = RenderBoth(wall, size);
    const double diff = render_testing::MeanAbsDiff(p.embree.rgb, p.osmesa.rgb);
    std::printf("%dx%d textured wall: mean |rgb diff| %.3f\n", size, size, diff);
    EXPECT_LT(diff, kMaxMeanRgbDiff) << size;
    for (const render_testing::Frame* f : {&p.embree, &p.osmesa}) {
      const int q = size / 4, r = 3 * size / 4;
      const uint8_t* tl = Pixel(*f, size, q, q);
      const uint8_t* tr = Pixel(*f, size, r, q);
      const uint8_t* bl = Pixel(*f, size, q, r);
      const uint8_t* br = Pixel(*f, size, r, r);
      EXPECT_GT(tl[0], 2 * tl[1]) << "red at the top left, " << size;
      EXPECT_GT(tr[1], 2 * tr[0]) << "green at the top right, " << size;
      EXPECT_GT(bl[2], 2 * bl[0]) << "blue at the bottom left, " << size;
      EXPECT_GT(br[0], 100);
      EXPECT_GT(br[2], 100) << "white at the bottom right, " << size;
    }
  }
}

TEST(TextureTest, AFineCheckerboardSeenSmallIsFilteredToItsMean) {
  // 512 x 512 one-texel squares over a wall that a 64x64 frame spans with
  // 8 texels per pixel: mip filtering draws it as its mean (sRGB 188),
  // like a plain wall of that colour. Sampling level 0 instead would give
  // black and white pixels (nearest) or 128 (bilinear between centres).
  const TextureImage fine = MakeTexture(Image(512, 512,
                                              [](int x, int y) {
                                                const uint8_t v = (x + y) % 2 ? 255 : 0;
                                                return std::array<uint8_t, 3>{v, v, v};
                                              }),
                                        {1, 1, 1}, Wrap::kRepeat, Wrap::kRepeat, "fine");
  const Pair textured = RenderBoth(ViewFillingWall({0, 0, 0}, &fine), 64);
  const Pair plain = RenderBoth(ViewFillingWall({188, 188, 188}, nullptr), 64);
  const double embree = render_testing::MeanAbsDiff(textured.embree.rgb, plain.embree.rgb);
  const double osmesa = render_testing::MeanAbsDiff(textured.osmesa.rgb, plain.osmesa.rgb);
  std::printf("fine checkerboard vs plain 188: embree %.3f, osmesa %.3f\n", embree, osmesa);
  EXPECT_LT(embree, 2.0);
  EXPECT_LT(osmesa, 2.0);
}

TEST(TextureTest, VertexColoursAndNormalsShadeAlikeInBothBackends) {
  Scene coloured = ViewFillingWall({255, 255, 255}, nullptr);
  coloured.colors = {{1.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, {0.f, 0.f, 1.f}, {1.f, 0.f, 0.f}};
  const Pair c = RenderBoth(coloured, 64);
  EXPECT_LT(render_testing::MeanAbsDiff(c.embree.rgb, c.osmesa.rgb), kMaxMeanRgbDiff);
  for (const render_testing::Frame* f : {&c.embree, &c.osmesa}) {
    const uint8_t* left = Pixel(*f, 64, 2, 32);
    const uint8_t* right = Pixel(*f, 64, 61, 32);
    EXPECT_GT(left[0], 4 * left[2]) << "red on the left";
    EXPECT_GT(right[2], 4 * right[0]) << "blue on the right";
  }
  // The eye light lights a wall with its geometric normal symmetrically;
  // vertex normals tilted toward +x make its left half brighter (the light
  // reaches it more head-on). Stored backwards, they are turned to the seen
  // side and give the same picture.
  const Scene flat = ViewFillingWall({200, 200, 200}, nullptr);
  Scene tilted = flat;
  tilted.normals.assign(4, Vec3f{0.6f, 0.f, 0.8f});
  Scene backwards = flat;
  backwards.normals.assign(4, Vec3f{-0.6f, 0.f, -0.8f});
  const auto sides = [](const render_testing::Frame& f) {
    double left = 0, right = 0;
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 16; ++x) {
        left += Pixel(f, 64, x, y)[0];
        right += Pixel(f, 64, 63 - x, y)[0];
      }
    }
    return std::pair<double, double>{left / (16 * 64), right / (16 * 64)};
  };
  const Pair pf = RenderBoth(flat, 64), pt = RenderBoth(tilted, 64), pb = RenderBoth(backwards, 64);
  for (const Pair* p : {&pf, &pt, &pb}) {
    EXPECT_LT(render_testing::MeanAbsDiff(p->embree.rgb, p->osmesa.rgb), kMaxMeanRgbDiff);
  }
  const auto [fl, fr] = sides(pf.embree);
  const auto [tl, tr] = sides(pt.embree);
  std::printf("left/right brightness: geometric %.1f/%.1f, tilted normals %.1f/%.1f\n", fl, fr, tl,
              tr);
  EXPECT_NEAR(fl, fr, 1.0);
  EXPECT_GT(tl, tr + 10.0);
  EXPECT_EQ(pt.embree.rgb, pb.embree.rgb);
}

TEST(TextureTest, ABakedHouseLooksLikeItsProceduralOriginalInBothBackends) {
  const Scene original = DemoHouse({});
  const Scene baked = BakeTextures(original, {});
  ASSERT_EQ(baked.uvs.size(), baked.vertices.size());
  ASSERT_FALSE(baked.images.empty());
  for (const Material& m : baked.materials) EXPECT_EQ(m.texture, Texture::kPlain) << m.name;
  // The same house in flat colours: how far a picture without the patterns is.
  Scene flat = original;
  for (Material& m : flat.materials) m.texture = Texture::kPlain;
  const int size = 224;
  auto embree_of = [&](const Scene& s) {
    return MakeRenderer(Config(kBackendEmbree, size, size), render_testing::Share(s));
  };
  auto r_original = embree_of(original), r_baked = embree_of(baked), r_flat = embree_of(flat);
  auto r_baked_gl = MakeRenderer(Config(kBackendOsmesa, size, size), render_testing::Share(baked));
  const std::vector<Pose> poses = {{{2.f, 0.f, 3.f}, 0.f},
                                   {{6.f, 0.f, 2.f}, 1.3f},
                                   {{10.f, 0.f, 6.f}, -2.4f},
                                   {{17.f, 0.f, 1.5f}, 0.7f}};
  // What the patterns add to a picture is its difference from the flat
  // house's (the same geometry and light): the baked house's must follow
  // the original's, pixel by pixel (their correlation over every pose).
  double sxy = 0, sxx = 0, syy = 0, sx = 0, sy = 0, n = 0;
  for (size_t p = 0; p < poses.size(); ++p) {
    const auto o = RenderOne(r_original.get(), poses[p]);
    const auto b = RenderOne(r_baked.get(), poses[p]);
    const auto f = RenderOne(r_flat.get(), poses[p]);
    const auto g = RenderOne(r_baked_gl.get(), poses[p]);
    const double baked_diff = render_testing::MeanAbsDiff(o.rgb, b.rgb);
    const double flat_diff = render_testing::MeanAbsDiff(o.rgb, f.rgb);
    const double backends = render_testing::MeanAbsDiff(b.rgb, g.rgb);
    std::printf(
        "pose %zu: |original - baked| %.3f, |original - flat| %.3f, baked embree-osmesa %.3f\n", p,
        baked_diff, flat_diff, backends);
    int moved = 0;
    for (size_t i = 0; i < o.depth.size(); ++i) moved += std::fabs(o.depth[i] - b.depth[i]) > 1e-3f;
    EXPECT_LE(moved, size * size / 100) << "the same geometry, pose " << p;
    for (size_t i = 0; i < o.rgb.size(); ++i) {
      const double x = static_cast<double>(o.rgb[i]) - f.rgb[i];
      const double y = static_cast<double>(b.rgb[i]) - f.rgb[i];
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y, n += 1;
    }
    EXPECT_LT(backends, kMaxMeanRgbDiff) << "pose " << p;
  }
  const double corr = (sxy / n - sx / n * sy / n) /
                      std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
  std::printf("correlation of the patterns' effect, original and baked: %.3f\n", corr);
  EXPECT_GT(corr, 0.5) << "the baked patterns are where the procedural ones were";
  EXPECT_THROW(BakeTextures(original, {0.f, 128}), Error);
  EXPECT_THROW(BakeTextures(original, {4.f, 0}), Error);
  EXPECT_THROW(BakeTextures(original, {100.f, 4096}), Error);
}

TEST(TextureTest, HabitatsTexturedChairIsDrawnWithItsImageByBothBackends) {
  const char* real = std::getenv("BUDVLN_REAL_DATA");
  if (real == nullptr) GTEST_SKIP() << "BUDVLN_REAL_DATA is not set: habitat's chair not read";
  const std::filesystem::path path =
      std::filesystem::path(real) / "habitat-sim" / "objects" / "chair.glb";
  const Scene chair = LoadScene(path.string(), SceneFrame::kYUp);
  ASSERT_EQ(chair.images.size(), 1u) << "one embedded JPEG";
  const MipLevel& level0 = chair.images[0].levels[0];
  EXPECT_GT(level0.width, 16);
  EXPECT_EQ(chair.images[0].levels.back().width, 1);
  ASSERT_EQ(chair.uvs.size(), chair.vertices.size());
  ASSERT_EQ(chair.normals.size(), chair.vertices.size());
  // The same chair without its image: the material's flat colour.
  Scene untextured = chair;
  untextured.images.clear();
  untextured.uvs.clear();
  for (Material& m : untextured.materials) m.image = -1;
  // The agent 0.6 m in front of the chair (a bar stool, +Z side), its eye
  // (1.25 m above its feet) half way up the stool, looking at it.
  const float cx = (chair.bounds.min[0] + chair.bounds.max[0]) / 2;
  const float eye = (chair.bounds.min[1] + chair.bounds.max[1]) / 2;
  const Pose pose{{cx, eye - EyeHeight(), chair.bounds.max[2] + 0.6f}, 0.f};
  const int size = 128;
  const Pair t = RenderBoth(chair, size, pose);
  const Pair u = RenderBoth(untextured, size, pose);
  std::set<uint32_t> colours;
  int hits = 0;
  double texture_effect = 0;  // mean |textured - untextured| per channel of the chair's pixels
  const float background = static_cast<float>(Config(kBackendEmbree, size, size).max_depth_m);
  for (size_t i = 0; i < t.embree.depth.size(); ++i) {
    if (t.embree.depth[i] >= background) continue;
    ++hits;
    const uint8_t* p = t.embree.rgb.data() + 3 * i;
    const uint8_t* q = u.embree.rgb.data() + 3 * i;
    colours.insert(uint32_t{p[0]} << 16 | uint32_t{p[1]} << 8 | p[2]);
    for (int c = 0; c < 3; ++c) texture_effect += std::abs(int{p[c]} - int{q[c]});
  }
  texture_effect /= 3.0 * std::max(hits, 1);
  const double agreement = render_testing::MeanAbsDiff(t.embree.rgb, t.osmesa.rgb);
  std::printf(
      "chair: %dx%d image, %zu levels; %d of %d pixels hit, %zu colours; mean |rgb diff| "
      "embree-osmesa %.3f, textured-untextured %.3f\n",
      level0.width, level0.height, chair.images[0].levels.size(), hits, size * size, colours.size(),
      agreement, texture_effect);
  EXPECT_GT(hits, size * size / 25) << "the chair is in view";
  EXPECT_GT(colours.size(), 50u) << "its texture shows";
  EXPECT_LT(agreement, kMaxMeanRgbDiff);
  EXPECT_GT(texture_effect, 10.0) << "the image, not the flat colour, is drawn";
}

}  // namespace
}  // namespace budvln::env
