#include "env/gen/vocab.h"

#include <set>

#include "env/gen/instructions.h"

namespace budvln::env::gen {

Vocab Vocab::FromTexts(const std::vector<std::string>& texts) {
  std::set<std::string> tokens;
  for (const std::string& t : texts) {
    for (std::string& tok : Tokenize(t)) tokens.insert(std::move(tok));
  }
  Vocab v;
  v.words_ = {kPadToken, kUnkToken};
  v.words_.insert(v.words_.end(), tokens.begin(), tokens.end());
  for (size_t i = 0; i < v.words_.size(); ++i) v.index_[v.words_[i]] = static_cast<int32_t>(i);
  return v;
}

int32_t Vocab::Index(const std::string& token) const {
  auto it = index_.find(token);
  return it == index_.end() ? kUnkIndex : it->second;
}

std::vector<int32_t> Vocab::Encode(const std::string& text, int32_t length) const {
  std::vector<int32_t> ids;
  for (const std::string& t : Tokenize(text)) {
    if (static_cast<int32_t>(ids.size()) == length) break;
    ids.push_back(Index(t));
  }
  ids.resize(length, kPadIndex);
  return ids;
}

}  // namespace budvln::env::gen
