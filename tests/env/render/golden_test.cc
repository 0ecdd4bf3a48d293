// Golden images: the hand-built room (render_testing.h) at 64x64 from a fixed
// pose, per backend, against PNGs checked in under golden/. Tolerance: mean
// absolute byte difference at most kMaxMeanDiff and at least kMinExactShare
// of the bytes within kByteSlack; it absorbs float differences between
// compilers, CPUs (Embree's ISA) and Mesa versions, not a change of shading.
// To regenerate after a deliberate change of the pictures:
//   BUDVLN_UPDATE_GOLDEN=1 <build>/tests/env/render/budvln_test_env_render --gtest_filter='Golden*'
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string_view>

#include "env/render/image_io.h"
#include "render_testing.h"
#include "testing.h"

namespace budvln::env {
namespace {

constexpr int kSize = 64;
constexpr double kMaxMeanDiff = 0.5;
constexpr int kByteSlack = 2;
constexpr double kMinExactShare = 0.99;

class GoldenTest : public ::testing::TestWithParam<const char*> {};

TEST_P(GoldenTest, GoldenRoomMatchesCheckedInImage) {
  const std::string backend = GetParam();
  const auto path = testing::SourceDir() / "tests/env/render/golden" / (backend + "_room.png");
  auto renderer = MakeRenderer(render_testing::Config(backend, kSize, kSize),
                               render_testing::Share(render_testing::GoldenRoom()));
  const Pose pose{{2.5f, 0.f, 5.5f}, 0.f};
  const auto frame = render_testing::RenderOne(renderer.get(), pose);
  // Only BUDVLN_UPDATE_GOLDEN=1 rewrites the images (and skips the check).
  const char* update = std::getenv("BUDVLN_UPDATE_GOLDEN");
  if (update != nullptr && std::string_view(update) == "1") {
    WritePng(path.string(), frame.rgb, kSize, kSize);
    GTEST_SKIP() << "wrote " << path;
  }
  const RgbImage golden = ReadPng(path.string());
  ASSERT_EQ(golden.width, kSize);
  ASSERT_EQ(golden.height, kSize);
  size_t close = 0;
  for (size_t i = 0; i < golden.rgb.size(); ++i) {
    close += std::abs(int{golden.rgb[i]} - int{frame.rgb[i]}) <= kByteSlack;
  }
  EXPECT_LE(render_testing::MeanAbsDiff(golden.rgb, frame.rgb), kMaxMeanDiff);
  EXPECT_GE(static_cast<double>(close) / golden.rgb.size(), kMinExactShare);
  // The picture is not trivially dark or uniform: a broken light or texture
  // must not match a golden image made from the same breakage by accident.
  double mean = 0;
  for (uint8_t v : frame.rgb) mean += v;
  mean /= frame.rgb.size();
  EXPECT_GT(mean, 60.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, GoldenTest, ::testing::ValuesIn(render_testing::kBackends));

}  // namespace
}  // namespace budvln::env
