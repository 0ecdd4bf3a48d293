// Seeded, portable random numbers with named streams.
//
// Every random choice in budvln draws from an Rng derived from (seed, stream
// name, index), e.g. Rng::Stream(task_seed, "sample", env_index), so a result
// depends only on its seed and never on thread count or timing. The generator
// is xoshiro256** seeded through splitmix64; the distributions below are our
// own (std:: distributions differ between standard libraries), so the same
// seed gives the same numbers on every platform.
//
// Thread safety: an Rng is a value; use one per thread or guard it.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>

namespace budvln {

class Rng {
 public:
  using State = std::array<uint64_t, 4>;

  explicit Rng(uint64_t seed = 0);

  // An independent stream identified by a name and an index.
  static Rng Stream(uint64_t seed, std::string_view name, uint64_t index = 0);

  uint64_t Next();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n); n must be > 0. Unbiased (rejection sampling).
  uint64_t UniformInt(uint64_t n);
  // Uniform integer in [lo, hi] (inclusive); requires lo <= hi.
  int64_t UniformRange(int64_t lo, int64_t hi);
  // Standard normal (Box-Muller, one draw per call).
  double Normal();
  bool Bernoulli(double p) { return Uniform() < p; }

  // Fisher-Yates shuffle of [first, last).
  template <typename It>
  void Shuffle(It first, It last) {
    const auto n = static_cast<uint64_t>(last - first);
    for (uint64_t i = n; i > 1; --i) {
      std::swap(first[i - 1], first[UniformInt(i)]);
    }
  }

  const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

 private:
  State state_;
};

// 64-bit FNV-1a of a string; stable across runs and platforms.
uint64_t HashName(std::string_view name);
// A well-mixed combination of two 64-bit values (splitmix64 finaliser).
uint64_t MixSeed(uint64_t a, uint64_t b);

}  // namespace budvln
