// Episode video helpers: the poses along a reference path, the text overlay
// and the video files (both container types this build supports).
#include "env/render/video.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/error.h"
#include "testing.h"

namespace budvln::env {
namespace {

constexpr double kTurnDeg = 15.0;
constexpr double kStep = 0.25;

TEST(PosesAlongPathTest, TurnsInFifteenDegreeStepsThenWalksInQuarterMetres) {
  // Start at the origin facing -Z; the path goes 1 m along -Z, then 0.5 m along -X.
  const std::vector<Vec3d> path = {{0, 0, 0}, {0, 0, -1}, {-0.5, 0, -1}};
  const auto poses = PosesAlongPath(path, 0.0, kStep, kTurnDeg);
  // 1 start + 4 steps + 6 turns of 15 deg (to face -X, yaw +90) + 2 steps.
  ASSERT_EQ(poses.size(), 13u);
  EXPECT_FLOAT_EQ(poses[4].position[2], -1.f);
  for (int k = 1; k <= 6; ++k) {
    EXPECT_NEAR(poses[4 + k].yaw, k * kTurnDeg * std::numbers::pi / 180.0, 1e-5);
    EXPECT_FLOAT_EQ(poses[4 + k].position[2], -1.f);
  }
  EXPECT_NEAR(poses.back().position[0], -0.5f, 1e-6);
  EXPECT_NEAR(poses.back().yaw, std::numbers::pi / 2, 1e-5);
  EXPECT_THROW(PosesAlongPath(path, 0.0, 0.0, kTurnDeg), Error);
}

TEST(PosesAlongPathTest, YawOfAQuaternionFollowsTheConvention) {
  // A rotation of +90 degrees about +Y: [0, sin 45, 0, cos 45].
  const double s = std::sin(std::numbers::pi / 4);
  EXPECT_NEAR(YawOfQuaternion({0, s, 0, s}), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(YawOfQuaternion({0, 0, 0, 1}), 0.0, 1e-12);
}

TEST(VideoTest, OverlayDarkensTheTopAndWritesText) {
  constexpr int kW = 160, kH = 120;
  std::vector<uint8_t> rgb(kW * kH * 3, 200);
  OverlayText(rgb, kW, kH, "Walk past the red sofa and stop at the door.");
  int white = 0, dark = 0;
  for (int y = 0; y < kH / 4; ++y) {
    for (int x = 0; x < kW; ++x) {
      const uint8_t v = rgb[(y * kW + x) * 3];
      white += v > 230;
      dark += v < 100;
    }
  }
  EXPECT_GT(white, 20) << "text pixels";
  EXPECT_GT(dark, kW) << "darkened band";
  EXPECT_EQ(rgb[((kH - 1) * kW) * 3], 200) << "the bottom row is untouched";
}

TEST(VideoTest, WritesMp4AndAvi) {
  testing::TempDir dir;
  constexpr int kW = 64, kH = 48;
  std::vector<uint8_t> rgb(kW * kH * 3, 90);
  for (const char* name : {"a.mp4", "a.avi"}) {
    const auto path = (dir / name).string();
    VideoFile video(path, kW, kH, 10.0);
    for (int i = 0; i < 5; ++i) video.Write(rgb);
    video.Close();
    EXPECT_GT(std::filesystem::file_size(path), 0u) << name;
  }
  EXPECT_THROW(VideoFile((dir / "a.gif").string(), kW, kH, 10.0), Error);
}

}  // namespace
}  // namespace budvln::env
