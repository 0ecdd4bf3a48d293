// Gemm called from several threads at once (actor threads each run their own
// policy; a product's tiles run on the caller's Threads): every call's
// result equals the same product computed alone, on either library's side
// of gemm.cc's size threshold. Under TSan with the rest of this binary.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "core/rng.h"
#include "model/gemm.h"

namespace budvln::model {
namespace {

TEST(GemmConcurrentTest, ConcurrentCallsEqualSerialOnes) {
  struct Job {
    int M, N, K;
    std::vector<float> a, b, alone, together;
  };
  std::vector<Job> jobs;
  Rng rng(5);
  for (int j = 0; j < 8; ++j) {
    Job job{j % 2 ? 96 : 6, 70 + 3 * j, 130 - 5 * j, {}, {}, {}, {}};
    job.a.resize(size_t(job.M) * job.K);
    job.b.resize(size_t(job.K) * job.N);
    for (float& v : job.a) v = float(rng.Uniform(-1, 1));
    for (float& v : job.b) v = float(rng.Uniform(-1, 1));
    job.alone.resize(size_t(job.M) * job.N);
    GemmNN<float>(nullptr, job.M, job.N, job.K, job.a.data(), job.b.data(), job.alone.data(),
                  false);
    jobs.push_back(std::move(job));
  }
  const Threads two(2);
  std::vector<std::thread> threads;
  for (size_t j = 0; j < jobs.size(); ++j) {
    threads.emplace_back([&, j] {
      Job& job = jobs[j];
      job.together.resize(job.alone.size());
      for (int rep = 0; rep < 20; ++rep) {
        GemmNN<float>(j % 4 == 0 ? &two : nullptr, job.M, job.N, job.K, job.a.data(), job.b.data(),
                      job.together.data(), false);
      }
    });
  }
  for (auto& t : threads) t.join();
  for (size_t j = 0; j < jobs.size(); ++j)
    EXPECT_EQ(jobs[j].alone, jobs[j].together) << "job " << j;
}

}  // namespace
}  // namespace budvln::model
