// Dataset files (env/dataset.h) on arbitrary JSON text: the episodes file,
// the ground-truth file and the R2R prediction file. The first byte picks
// which; the rest is the (uncompressed) text. Either an Error or a dataset.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "env/dataset.h"
#include "env/gzip.h"
#include "fuzz_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const std::string episodes = budvln::fuzz::ScratchPath("train.json.gz");
  static const std::string gt = budvln::fuzz::ScratchPath("train_gt.json.gz");
  static const std::string good = budvln::fuzz::ScratchPath("good.json.gz");
  static const std::string predictions = budvln::fuzz::ScratchPath("predictions.json");
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0:
        budvln::env::WriteGzipFile(episodes, text);
        budvln::env::ReadDatasetFiles(episodes, "", "train");
        break;
      case 1: {
        // The fuzzed ground truth with a fixed, valid episodes file: the
        // episodes of the gt seed (scripts/fuzz exports the path), so that
        // its keys name episodes and the gt parser is reached; without it,
        // an empty one (only the key checks are reached).
        static const std::string episodes_of_gt = [] {
          const char* given = std::getenv("BUDVLN_FUZZ_GT_EPISODES");
          if (given != nullptr) return std::string(given);
          budvln::env::WriteGzipFile(good,
                                     R"({"episodes": [], "instruction_vocab": {"word_list": []}})");
          return good;
        }();
        budvln::env::WriteGzipFile(gt, text);
        budvln::env::ReadDatasetFiles(episodes_of_gt, gt, "train");
        break;
      }
      default:
        budvln::fuzz::WriteScratch(predictions, data + 1, size - 1);
        budvln::env::ReadPredictions(predictions);
    }
  } catch (const budvln::Error& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) std::abort();
  }
  return 0;
}
