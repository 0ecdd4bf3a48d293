// Deterministic sample records for transport tests and benchmarks, and
// field-by-field equality (records have no operator==).
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/records.h"
#include "core/rng.h"
#include "core/run_id.h"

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
Weights MakeWeights(Rng* rng, size_t parameters, uint64_t version);
Status MakeStatus(Rng* rng);
Control MakeControl(Rng* rng);

bool Same(const Task& a, const Task& b);
bool Same(const Rollout& a, const Rollout& b);
bool Same(const Weights& a, const Weights& b);
bool Same(const Status& a, const Status& b);
bool Same(const Control& a, const Control& b);

// A domain id in [1, 200] held by no other test process or earlier call
// (budvln::testing::ReserveDomainId), so parallel tests do not cross-talk.
int FreshDomainId();

}  // namespace budvln::transport::testing
