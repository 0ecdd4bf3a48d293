// `budvln render` end to end: a still from a pose is the same picture in
// every process (and the same as the library renders), and an episode's
// reference path becomes a video with the instruction on it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "env/dataset.h"
#include "env/render/demo_house.h"
#include "env/render/image_io.h"
#include "env/render/renderer.h"
#include "env/render/video.h"
#include "sample_dataset.h"
#include "testing.h"

namespace budvln::env {
namespace {

namespace fs = std::filesystem;

TEST(RenderCli, AStillIsTheSamePictureInEveryProcess) {
  testing::TempDir dir;
  const std::string pose = "2.5,0,5.5,30";
  std::vector<RgbImage> images;
  for (const char* name : {"a.png", "b.png"}) {
    const std::string out = (dir.path() / name).string();
    const auto r =
        testing::RunBudvln("render --scene demo --pose " + pose + " --size 96x64 --out " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find(out + ": 96x64, embree"), std::string::npos) << r.out;
    images.push_back(ReadPng(out));
  }
  ASSERT_EQ(images[0].width, 96);
  ASSERT_EQ(images[0].height, 64);
  EXPECT_EQ(images[0].rgb, images[1].rgb) << "two processes rendered different bytes";

  // The library, in this process, from the same pose (yaw in degrees there).
  RenderConfig rc;
  rc.width = 96;
  rc.height = 64;
  auto renderer = MakeRenderer(rc, SharedRenderScene(std::make_shared<const Scene>(DemoHouse({}))));
  std::vector<uint8_t> rgb(renderer->rgb_size());
  renderer->Render(Pose{{2.5f, 0.f, 5.5f}, static_cast<float>(30 * std::numbers::pi / 180.0)}, rgb,
                   {});
  EXPECT_EQ(images[0].rgb, rgb);
}

TEST(RenderCli, AReferencePathBecomesAVideoAndAStrip) {
  testing::TempDir dir;
  const Dataset d = testing_data::MakeSampleDataset(2);
  testing_data::WriteSampleRoot(dir.path(), d);
  const Episode& e = d.episodes[0];
  const fs::path video = dir.path() / "reference.avi", strip = dir.path() / "strip.png";
  const auto r = testing::RunBudvln(
      "render --dataset " + dir.path().string() + " --split val_seen --episode " +
      std::to_string(e.episode_id) + " --set env.scenes_dir=" + (dir.path() / "scenes").string() +
      " --video " + video.string() + " --strip " + strip.string() + " --strip-frames 3");
  ASSERT_EQ(r.code, 0) << r.err;
  // One frame per pose the agent would pass through following the path.
  const EnvConfig ec;
  const size_t frames = PosesAlongPath(e.reference_path, YawOfQuaternion(e.start_rotation),
                                       ec.forward_step_m, ec.turn_deg)
                            .size();
  ASSERT_GT(frames, 3u);
  EXPECT_NE(r.out.find(std::to_string(frames) + " frames of 64x64 at 10.0 fps (reference path"),
            std::string::npos)
      << r.out;
  EXPECT_GT(fs::file_size(video), 1000u);
  const RgbImage s = ReadPng(strip.string());
  EXPECT_EQ(s.width, 3 * 64 + 2 * 2);  // three frames, 2-pixel gaps
  EXPECT_EQ(s.height, 64);
}

TEST(RenderCli, AnUnknownEpisodeIsOneLineNamingIt) {
  testing::TempDir dir;
  testing_data::WriteSampleRoot(dir.path(), testing_data::MakeSampleDataset(2));
  const auto r = testing::RunBudvln("render --dataset " + dir.path().string() +
                                    " --split val_seen --episode 999 --video " +
                                    (dir.path() / "v.avi").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("split 'val_seen' has no episode 999"), std::string::npos) << r.err;
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
}

}  // namespace
}  // namespace budvln::env
