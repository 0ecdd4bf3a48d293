// Checkpoints (model/checkpoint.h) on arbitrary bytes, into the parameters
// of a small policy and of its variant fed by a pretrained encoder (format
// version 2): either a one-line Error or the weights loaded. Seeds: a
// checkpoint of each (scripts/fuzz).
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/error.h"
#include "fuzz_model.h"
#include "model/checkpoint.h"
#include "model/policy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static budvln::model::Policy* plain = new budvln::model::Policy(budvln::fuzz::FuzzModel());
  static budvln::model::Policy* encoded =
      new budvln::model::Policy(budvln::fuzz::FuzzEncoderModel());
  for (budvln::model::Policy* policy : {plain, encoded}) {
    try {
      budvln::model::ParseCheckpoint(std::string_view(reinterpret_cast<const char*>(data), size),
                                     "fuzz.ckpt", &policy->params());
    } catch (const budvln::Error& e) {
      if (std::string(e.what()).find('\n') != std::string::npos) std::abort();
    }
  }
  return 0;
}
