// The two backends draw the same pictures: on the demo house, from poses in
// several rooms and at several resolutions, depth agrees within 2 cm on at
// least 99% of the pixels away from depth edges, and the mean absolute RGB
// difference stays under kMaxMeanRgbDiff.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "env/render/demo_house.h"
#include "render_testing.h"

namespace budvln::env {
namespace {

using render_testing::Config;
using render_testing::RenderOne;

constexpr float kDepthTolerance = 0.02f;  // m
constexpr double kMinDepthAgreement = 0.99;
// A pixel is an edge when the inverse depth around it bends by more than
// this (1/m) along any of the four lines through it: inverse depth is affine
// in the image across a plane, so planes (even a floor at a grazing angle)
// are judged, while silhouettes and creases, where the two backends may
// legitimately see different surfaces, are not.
constexpr float kEdgeBend = 0.02f;
// Mean absolute difference per RGB byte (0..255). What remains is texture
// boundaries (plank gaps, grout) that a pixel centre straddles differently
// by float rounding of the hit point, and rounding of the final byte.
constexpr double kMaxMeanRgbDiff = 1.0;  // measured at most 0.61 (docs/benchmarks.md)

bool IsEdge(const std::vector<float>& d, int w, int h, int x, int y) {
  const auto inv = [&](int px, int py) {
    px = std::clamp(px, 0, w - 1);
    py = std::clamp(py, 0, h - 1);
    return 1.f / d[static_cast<size_t>(py) * w + px];
  };
  const float c = inv(x, y);
  constexpr int kLines[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (const auto& l : kLines) {
    const float bend = inv(x + l[0], y + l[1]) + inv(x - l[0], y - l[1]) - 2.f * c;
    if (std::fabs(bend) > kEdgeBend) return true;
  }
  return false;
}

TEST(BackendAgreementTest, SameDepthAndNearlySameColours) {
  auto scene = render_testing::Share(DemoHouse({}));
  const std::vector<Pose> poses = {{{2.f, 0.f, 3.f}, 0.f},    {{6.f, 0.f, 2.f}, 1.3f},
                                   {{10.f, 0.f, 6.f}, -2.4f}, {{14.f, 0.f, 5.f}, 3.1f},
                                   {{17.f, 0.f, 1.5f}, 0.7f}, {{3.f, 0.f, 2.f}, -1.57f}};
  struct Size {
    int w, h;
    double hfov;
  };
  for (const Size& s : {Size{64, 64, 90.0}, Size{224, 224, 90.0}, Size{160, 120, 79.0}}) {
    auto embree = MakeRenderer(Config(kBackendEmbree, s.w, s.h, s.hfov), scene);
    auto osmesa = MakeRenderer(Config(kBackendOsmesa, s.w, s.h, s.hfov), scene);
    for (size_t p = 0; p < poses.size(); ++p) {
      const auto a = RenderOne(embree.get(), poses[p]);
      const auto b = RenderOne(osmesa.get(), poses[p]);
      int judged = 0, agree = 0;
      for (int y = 0; y < s.h; ++y) {
        for (int x = 0; x < s.w; ++x) {
          if (IsEdge(a.depth, s.w, s.h, x, y)) continue;
          const size_t i = static_cast<size_t>(y) * s.w + x;
          ++judged;
          agree += std::fabs(a.depth[i] - b.depth[i]) <= kDepthTolerance;
        }
      }
      EXPECT_GT(judged, s.w * s.h / 2) << "most pixels are not edges";
      const double fraction = static_cast<double>(agree) / judged;
      const double rgb_diff = render_testing::MeanAbsDiff(a.rgb, b.rgb);
      EXPECT_GE(fraction, kMinDepthAgreement) << s.w << "x" << s.h << " pose " << p;
      EXPECT_LT(rgb_diff, kMaxMeanRgbDiff) << s.w << "x" << s.h << " pose " << p;
      std::printf("%dx%d pose %zu: depth agreement %.4f, mean |rgb diff| %.3f\n", s.w, s.h, p,
                  fraction, rgb_diff);
    }
  }
}

}  // namespace
}  // namespace budvln::env
