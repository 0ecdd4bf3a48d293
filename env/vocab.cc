#include "env/vocab.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <utility>

#include "core/error.h"

namespace budvln::env {
namespace {

// Python's \w for ASCII, plus every non-ASCII byte (UTF-8 letters).
bool IsWordChar(unsigned char c) { return std::isalnum(c) || c == '_' || c >= 0x80; }

std::string Strip(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

}  // namespace

std::vector<std::string> Tokenize(std::string_view text) {
  std::string s;
  s.reserve(text.size() + 8);
  for (char c : text) s.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  // keep = ["'s"]: put a space in front of it.
  std::string kept;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.compare(i, 2, "'s") == 0) kept.push_back(' ');
    kept.push_back(s[i]);
  }
  // remove = [",", "?"].
  kept.erase(std::remove_if(kept.begin(), kept.end(), [](char c) { return c == ',' || c == '?'; }),
             kept.end());
  std::vector<std::string> tokens;
  size_t i = 0;
  while (i < kept.size()) {
    const bool word = IsWordChar(kept[i]) || kept[i] == '-';
    size_t j = i;
    while (j < kept.size() && (IsWordChar(kept[j]) || kept[j] == '-') == word) ++j;
    std::string t = Strip(std::string_view(kept).substr(i, j - i));
    if (!t.empty()) tokens.push_back(std::move(t));
    i = j;
  }
  return tokens;
}

Vocab::Vocab() : Vocab(std::vector<std::string>{kPadToken, kUnkToken}) {}

Vocab::Vocab(std::vector<std::string> word_list) : words_(std::move(word_list)) {
  if (words_.size() < 2) Fail("vocabulary: word_list needs at least the PAD and UNK words");
  for (size_t i = 0; i < words_.size(); ++i) {
    if (!index_.emplace(words_[i], static_cast<int32_t>(i)).second) {
      Fail("vocabulary: word_list has '{}' twice (at {})", words_[i], i);
    }
  }
}

Vocab Vocab::FromTexts(const std::vector<std::string>& texts) {
  std::set<std::string> words;
  for (const std::string& t : texts) {
    for (std::string& w : Tokenize(t)) words.insert(std::move(w));
  }
  words.erase(kPadToken);
  words.erase(kUnkToken);
  std::vector<std::string> list{kPadToken, kUnkToken};
  list.insert(list.end(), words.begin(), words.end());
  return Vocab(std::move(list));
}

int32_t Vocab::Id(std::string_view word) const {
  const auto it = index_.find(std::string(word));
  return it == index_.end() ? kUnkIndex : it->second;
}

std::vector<int32_t> HideWords(const std::vector<int32_t>& tokens) {
  std::vector<int32_t> hidden(tokens.size(), kPadIndex);
  for (size_t k = 0; k < tokens.size(); ++k) {
    if (tokens[k] != kPadIndex) hidden[k] = kUnkIndex;
  }
  return hidden;
}

std::vector<int32_t> Vocab::Encode(std::string_view text, int32_t length) const {
  std::vector<int32_t> ids;
  for (const std::string& t : Tokenize(text)) {
    if (static_cast<int32_t>(ids.size()) == length) break;
    ids.push_back(Id(t));
  }
  ids.resize(static_cast<size_t>(std::max(length, 0)), kPadIndex);
  return ids;
}

}  // namespace budvln::env
