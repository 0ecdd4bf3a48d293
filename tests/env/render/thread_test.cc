// Determinism across threads: 8 threads, each with its own renderer of one
// shared RenderScene, render the same poses and get exactly the bytes one
// thread gets, for both backends.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "env/render/demo_house.h"
#include "render_testing.h"

namespace budvln::env {
namespace {

constexpr int kThreads = 8;
constexpr int kRounds = 3;

class ThreadTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ThreadTest, EightThreadsGiveIdenticalBytes) {
  auto scene = render_testing::Share(DemoHouse({}));
  const RenderConfig config = render_testing::Config(GetParam(), 64, 64);
  const std::vector<Pose> poses = {{{2.f, 0.f, 3.f}, 0.f},
                                   {{6.f, 0.f, 2.f}, 1.3f},
                                   {{10.f, 0.f, 6.f}, -2.4f},
                                   {{14.f, 0.f, 5.f}, 3.1f}};
  const auto render_all = [&](std::vector<uint8_t>* rgb, std::vector<float>* depth) {
    auto renderer = MakeRenderer(config, scene);
    rgb->resize(poses.size() * renderer->rgb_size());
    depth->resize(poses.size() * renderer->depth_size());
    for (int round = 0; round < kRounds; ++round) renderer->RenderBatch(poses, *rgb, *depth);
  };
  std::vector<uint8_t> ref_rgb;
  std::vector<float> ref_depth;
  render_all(&ref_rgb, &ref_depth);
  std::vector<std::vector<uint8_t>> rgb(kThreads);
  std::vector<std::vector<float>> depth(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] { render_all(&rgb[t], &depth[t]); });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(rgb[t], ref_rgb) << "thread " << t;
    EXPECT_EQ(depth[t], ref_depth) << "thread " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ThreadTest, ::testing::ValuesIn(render_testing::kBackends));

}  // namespace
}  // namespace budvln::env
