// "No allocation per frame": once a renderer has drawn its first
// frame, further frames allocate nothing through operator new, whatever the
// pose, for both backends. A binary of its own: it replaces the global
// operator new / delete to count, which must not affect other tests.
// (Only C++ allocations are counted: Embree's and Mesa's own C allocations
// are theirs to manage.)
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "env/render/demo_house.h"
#include "render_testing.h"

// GCC cannot see that new and delete are replaced as a pair (both malloc /
// free) and warns of a mismatch where gtest's code deletes.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace budvln::env {
namespace {

class AllocTest : public ::testing::TestWithParam<const char*> {};

TEST(AllocCounter, SeesAnAllocation) {  // the counter this test relies on works
  g_allocations = 0;
  g_counting = true;
  auto v = std::make_unique<std::vector<int>>(10);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 2);  // the vector and its elements
  g_allocations = 0;
}

TEST_P(AllocTest, FramesAfterTheFirstAllocateNothing) {
  auto scene = render_testing::Share(DemoHouse({}));
  const RenderConfig config = render_testing::Config(GetParam(), 64, 64);
  auto renderer = MakeRenderer(config, scene);
  std::vector<uint8_t> rgb(renderer->rgb_size());
  std::vector<float> depth(renderer->depth_size());
  renderer->Render({{2.f, 0.f, 3.f}, 0.f}, rgb, depth);  // warm-up
  const std::vector<Pose> poses = {{{6.f, 0.f, 2.f}, 1.3f},
                                   {{10.f, 0.f, 6.f}, -2.4f},
                                   {{14.f, 0.f, 5.f}, 3.1f},
                                   {{2.f, 0.f, 3.f}, 0.7f}};
  g_counting = true;
  for (int round = 0; round < 5; ++round) {
    for (const Pose& p : poses) renderer->Render(p, rgb, depth);
    for (const Pose& p : poses) renderer->Render(p, rgb, {});  // RGB only
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "operator new calls while rendering 40 frames";
}

INSTANTIATE_TEST_SUITE_P(Backends, AllocTest, ::testing::Values("embree", "osmesa"));

}  // namespace
}  // namespace budvln::env
