// Checkpoints (model/checkpoint.h) on arbitrary bytes, into the parameters
// of a small policy: either a one-line Error or the weights loaded. Seeds: a
// checkpoint of that policy (scripts/fuzz).
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/error.h"
#include "fuzz_model.h"
#include "model/checkpoint.h"
#include "model/policy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static budvln::model::Policy* policy = new budvln::model::Policy(budvln::fuzz::FuzzModel());
  try {
    budvln::model::ParseCheckpoint(std::string_view(reinterpret_cast<const char*>(data), size),
                                   "fuzz.ckpt", &policy->params());
  } catch (const budvln::Error& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) std::abort();
  }
  return 0;
}
