// Deterministic sample records for transport tests and benchmarks, and
// member-by-member equality over the records' field lists (core/records.h;
// records have no operator==).
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/records.h"
#include "core/rng.h"
#include "core/run_id.h"
#include "members.h"

namespace budvln::transport::testing {

// The run of the records these tests send (any valid id would do), and one
// that is not it.
inline constexpr RunId kTestRun{0x7e57'0000'0000'0001ull, 0x0000'0000'0000'00a1ull};
inline constexpr RunId kOtherRun{0x7e57'0000'0000'0002ull, 0x0000'0000'0000'00b2ull};

Task MakeTask(Rng* rng);
// A rollout of `trajectories` trajectories of `steps` steps each, with
// side x side RGB pixels (kind kPixels) or `dim`-float features (kFeatures).
Rollout MakeRollout(Rng* rng, ObsKind kind, int trajectories, int steps, int side = 64,
                    int dim = 128);
// The same with frames that carry 16-bit depth: with RGB too (`rgb`) or
// depth alone (model.inputs rgbd or depth).
Rollout MakeDepthRollout(Rng* rng, bool rgb, int trajectories, int steps, int side = 64);
Weights MakeWeights(Rng* rng, size_t parameters, uint64_t version);
Status MakeStatus(Rng* rng);
Control MakeControl(Rng* rng);

// Whether every member of a and b is equal (budvln::testing::SameMembers).
template <typename T>
bool Same(const T& a, const T& b) {
  return budvln::testing::SameMembers(a, b);
}

// A domain id in [1, 200] held by no other test process or earlier call
// (budvln::testing::ReserveDomainId), so parallel tests do not cross-talk.
int FreshDomainId();

}  // namespace budvln::transport::testing
