// The instruction vocabulary of a generated dataset, in the R2R-CE layout
// (REFERENCE.md "instruction_vocab"): word_list[0] = "<PAD>" (PAD_INDEX 0),
// word_list[1] = "<UNK>" (UNK_INDEX 1), then every token of every
// instruction of the dataset, sorted, so the same instructions always give
// the same vocabulary.
//
// Thread safety: a value; const members may be read from any thread.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace budvln::env::gen {

inline constexpr int32_t kPadIndex = 0;
inline constexpr int32_t kUnkIndex = 1;
inline constexpr const char* kPadToken = "<PAD>";
inline constexpr const char* kUnkToken = "<UNK>";

class Vocab {
 public:
  // The vocabulary of the tokens (instructions.h Tokenize) of `texts`.
  static Vocab FromTexts(const std::vector<std::string>& texts);

  const std::vector<std::string>& words() const { return words_; }
  int32_t Index(const std::string& token) const;  // kUnkIndex when absent
  // Token ids of `text`, zero padded (or cut) to `length`.
  std::vector<int32_t> Encode(const std::string& text, int32_t length) const;

 private:
  std::vector<std::string> words_;
  std::map<std::string, int32_t> index_;
};

}  // namespace budvln::env::gen
