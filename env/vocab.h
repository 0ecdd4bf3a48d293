// The instruction vocabulary of an R2R_VLNCE_v1-3 dataset and tokenisation.
//
// Token ids index word_list; PAD is 0 and UNK is 1 (docs/reference.md), so
// word_list starts with "<PAD>", "<UNK>" (any spelling is accepted when reading). Tokenize() is
// habitat-lab's VocabDict.tokenize: lower-case, " 's" split off, "," and "?" removed, then the text
// is split into runs of word characters (letters, digits, '_', '-') and runs of other characters,
// each stripped of spaces, empty ones dropped.
//
// Thread safety: Vocab is immutable after construction and may be shared.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace budvln::env {

inline constexpr int32_t kPadIndex = 0;
inline constexpr int32_t kUnkIndex = 1;
inline constexpr const char* kPadToken = "<PAD>";
inline constexpr const char* kUnkToken = "<UNK>";

std::vector<std::string> Tokenize(std::string_view text);

// The instruction with every word replaced by kUnkIndex and its padding and
// length kept: what an instruction-blind agent is told (Blind::kInstruction).
std::vector<int32_t> HideWords(const std::vector<int32_t>& tokens);

class Vocab {
 public:
  Vocab();  // just "<PAD>" and "<UNK>"
  // From a word_list; its first two entries are taken as PAD and UNK.
  // Throws Error if it has fewer than two words or a duplicate.
  explicit Vocab(std::vector<std::string> word_list);
  // "<PAD>", "<UNK>", then every token of `texts` sorted (deterministic).
  static Vocab FromTexts(const std::vector<std::string>& texts);

  const std::vector<std::string>& words() const { return words_; }
  size_t size() const { return words_.size(); }
  int32_t Id(std::string_view word) const;  // kUnkIndex when unknown
  // Token ids of `text`, cut or zero padded to `length`.
  std::vector<int32_t> Encode(std::string_view text, int32_t length) const;

 private:
  std::vector<std::string> words_;
  std::unordered_map<std::string, int32_t> index_;
};

}  // namespace budvln::env
