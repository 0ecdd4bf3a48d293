// Writes the records fuzzer's seed corpus: one encoding of each record kind
// (and of a few shapes of rollout, and two of another run) into the
// directory given as argv[1].
#include <cstdio>
#include <string>
#include <vector>

#include "sample_records.h"
#include "transport/codec.h"

namespace {

// Seeds of the readers' run (budvln::transport::testing::kTestRun, the
// fuzzer's reader run) and of another one.
template <typename R>
void Write(const std::string& dir, const std::string& name, const R& record,
           const budvln::RunId& run = budvln::transport::testing::kTestRun) {
  std::vector<uint8_t> bytes;
  budvln::transport::Encode(record, run, &bytes);
  FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: budvln_fuzz_seeds DIR\n");
    return 2;
  }
  namespace t = budvln::transport::testing;
  const std::string dir = argv[1];
  budvln::Rng rng(1);
  Write(dir, "task", t::MakeTask(&rng));
  Write(dir, "rollout_pixels", t::MakeRollout(&rng, budvln::ObsKind::kPixels, 2, 3, 8));
  Write(dir, "rollout_features", t::MakeRollout(&rng, budvln::ObsKind::kFeatures, 1, 4, 0, 16));
  Write(dir, "weights", t::MakeWeights(&rng, 64, 3));
  Write(dir, "status", t::MakeStatus(&rng));
  Write(dir, "control", t::MakeControl(&rng));
  Write(dir, "control_other_run", t::MakeControl(&rng), t::kOtherRun);
  Write(dir, "task_other_run", t::MakeTask(&rng), t::kOtherRun);
  return 0;
}
