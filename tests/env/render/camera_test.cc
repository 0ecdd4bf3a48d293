// Camera geometry, checked against numbers derived here from first
// principles (not from camera.h): where a wall at a known distance appears,
// where a pole moves when the agent turns by 15 degrees, and what a view of
// nothing looks like. Every test runs on both backends.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "render_testing.h"

namespace budvln::env {
namespace {

using render_testing::Config;
using render_testing::RenderOne;
using render_testing::Share;

struct Size {
  int width, height;
  double hfov_deg;
};
constexpr Size kSizes[] = {{64, 64, 90.0}, {224, 224, 90.0}, {640, 480, 79.0}};
constexpr double kCameraHeight = 1.25;  // docs/reference.md "The task"
// Rows whose ray passes this close (in slope) to the wall's top or bottom
// edge are not judged: which side they fall on is a rounding question.
constexpr double kSlopeTie = 1e-3;

double Radians(double deg) { return deg * std::numbers::pi / 180.0; }

class CameraTest : public ::testing::TestWithParam<const char*> {};

TEST_P(CameraTest, WallAtKnownDistanceFillsThePredictedRows) {
  constexpr float kDistance = 3.f;
  constexpr float kHeight = 2.f;
  auto scene = Share(render_testing::WallAhead(kDistance, kHeight, 100.f));
  for (const Size& size : kSizes) {
    // A scene without rooms is lit from the eye (shading.h); with no light
    // the wall has the ambient term alone, one value on every pixel.
    RenderConfig config = Config(GetParam(), size.width, size.height, size.hfov_deg);
    config.light_intensity = 0;
    auto renderer = MakeRenderer(config, scene);
    const auto frame = RenderOne(renderer.get(), Pose{});
    const double tan_v = std::tan(Radians(size.hfov_deg / 2)) * size.height / size.width;
    const double low = -kCameraHeight / kDistance;
    const double high = (kHeight - kCameraHeight) / kDistance;
    int wall_rows = 0;
    for (int y = 0; y < size.height; ++y) {
      const double slope = (1.0 - 2.0 * (y + 0.5) / size.height) * tan_v;
      if (std::fabs(slope - low) < kSlopeTie || std::fabs(slope - high) < kSlopeTie) continue;
      const bool on_wall = slope > low && slope < high;
      wall_rows += on_wall;
      for (int x = 0; x < size.width; ++x) {
        const size_t i = static_cast<size_t>(y) * size.width + x;
        if (on_wall) {
          ASSERT_NEAR(frame.depth[i], kDistance, 1e-3)
              << size.width << "x" << size.height << " row " << y << " col " << x;
          ASSERT_EQ(frame.rgb[3 * i], 200 * 35 / 100) << "ambient-lit plain wall, row " << y;
        } else {
          ASSERT_EQ(frame.depth[i], 10.f) << "row " << y << " col " << x;
          ASSERT_EQ(frame.rgb[3 * i], 0) << "background, row " << y;
        }
      }
    }
    // The wall covers (high - low) / (2 tan_v) of the rows, less the ties.
    EXPECT_GE(wall_rows, std::floor((high - low) / (2 * tan_v) * size.height) - 2);
  }
}

// The pole's centre column: the mean column of hit pixels on the horizon row.
double PoleColumn(const render_testing::Frame& f, int width, int height) {
  const int y = height / 2;
  double sum = 0;
  int n = 0;
  for (int x = 0; x < width; ++x) {
    if (f.depth[static_cast<size_t>(y) * width + x] < 10.f) {
      sum += x;
      ++n;
    }
  }
  return n > 0 ? sum / n : -1.0;
}

TEST_P(CameraTest, TurningFifteenDegreesShiftsThePoleAsPredicted) {
  constexpr float kAhead = 4.f;
  auto scene = Share(render_testing::Pole(0.f, -kAhead, 0.2f, 2.5f));
  for (const Size& size : kSizes) {
    auto renderer = MakeRenderer(Config(GetParam(), size.width, size.height, size.hfov_deg), scene);
    const double tan_h = std::tan(Radians(size.hfov_deg / 2));
    for (int k = -2; k <= 2; ++k) {
      Pose pose;
      pose.yaw = static_cast<float>(Radians(15.0 * k));
      const auto frame = RenderOne(renderer.get(), pose);
      // A left turn (positive yaw) moves what was ahead to the right: the
      // pole is at angle 15k degrees right of the new view axis; pixel
      // centres sit at x + 0.5.
      const double expected = (1.0 + std::tan(Radians(15.0 * k)) / tan_h) * size.width / 2.0 - 0.5;
      EXPECT_NEAR(PoleColumn(frame, size.width, size.height), expected, 0.75)
          << size.width << "x" << size.height << " turn " << 15 * k;
    }
  }
}

TEST_P(CameraTest, ViewOfNothingIsBackground) {
  RenderConfig config = Config(GetParam(), 32, 24);
  config.background_rgb = {10, 20, 30};
  auto wall = Share(render_testing::WallAhead(3.f, 2.f, 100.f));
  auto empty = Share(Scene{});
  Pose away;
  away.yaw = static_cast<float>(std::numbers::pi);  // facing +Z, the wall behind
  for (auto [scene, pose] : {std::pair{wall, away}, std::pair{empty, Pose{}}}) {
    auto renderer = MakeRenderer(config, scene);
    const auto frame = RenderOne(renderer.get(), pose);
    for (size_t i = 0; i < frame.depth.size(); ++i) {
      ASSERT_EQ(frame.depth[i], config.max_depth_m);
      ASSERT_EQ(frame.rgb[3 * i + 0], 10);
      ASSERT_EQ(frame.rgb[3 * i + 1], 20);
      ASSERT_EQ(frame.rgb[3 * i + 2], 30);
    }
  }
}

TEST_P(CameraTest, DepthIsClippedAtMaxDepth) {
  RenderConfig config = Config(GetParam(), 16, 16);
  config.max_depth_m = 2.0;
  auto renderer = MakeRenderer(config, Share(render_testing::WallAhead(3.f, 2.f, 100.f)));
  const auto frame = RenderOne(renderer.get(), Pose{});
  const size_t centre = 8 * 16 + 8;
  EXPECT_EQ(frame.depth[centre], 2.f);
  EXPECT_GT(frame.rgb[3 * centre], 0) << "the wall is still drawn beyond max depth";
}

TEST_P(CameraTest, BatchEqualsSingleViews) {
  auto scene = Share(render_testing::GoldenRoom());
  auto renderer = MakeRenderer(Config(GetParam(), 40, 30), scene);
  const std::vector<Pose> poses = {
      {{2.5f, 0.f, 5.f}, 0.f}, {{1.f, 0.f, 3.f}, 1.f}, {{4.f, 0.f, 4.f}, -2.f}};
  std::vector<uint8_t> rgb(poses.size() * renderer->rgb_size());
  std::vector<float> depth(poses.size() * renderer->depth_size());
  renderer->RenderBatch(poses, rgb, depth);
  for (size_t i = 0; i < poses.size(); ++i) {
    const auto one = RenderOne(renderer.get(), poses[i]);
    EXPECT_TRUE(std::equal(one.rgb.begin(), one.rgb.end(), rgb.begin() + i * one.rgb.size()));
    EXPECT_TRUE(
        std::equal(one.depth.begin(), one.depth.end(), depth.begin() + i * one.depth.size()));
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, CameraTest, ::testing::ValuesIn(render_testing::kBackends));

}  // namespace
}  // namespace budvln::env
