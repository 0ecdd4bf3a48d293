// Run states (learner/run_state.h, <run>/state/state.json) on arbitrary
// text: either a one-line Error or a state. Seeds: a state a store saved
// (scripts/fuzz).
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "fuzz_io.h"
#include "learner/run_state.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = budvln::fuzz::ScratchPath("state");
  static const bool made = std::filesystem::create_directories(dir) || true;
  (void)made;
  budvln::fuzz::WriteScratch(dir + "/state.json", data, size);
  try {
    budvln::learner::RunStateStore(dir).Load();
  } catch (const budvln::Error& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) std::abort();
  }
  return 0;
}
