// Natural-language instructions for a path, from its events (path_events.h):
// turns ("turn left at the doorway"), room transitions ("go into the
// kitchen"), landmarks passed ("walk past the blue sofa on your right") and
// a stopping description ("stop next to the red plant"), each with several
// phrasings and synonyms drawn from an Rng.
//
// Two styles:
//   kR2r  one or two short sentences, kR2rMinWords..kR2rMaxWords words, like
//         Room-to-Room: optional details are dropped to fit, fillers added.
//   kRxr  a longer step-by-step description (RxR-like), every event its own
//         sentence, with the start room and more landmarks.
//
// Every landmark an instruction names comes from the events, so it exists,
// is visible from the sample where it is mentioned, and is identifiable; when
// only its category is unique in the room the colour may be left out.
//
// Thread safety: pure functions of their arguments.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "env/scene.h"
#include "gen/path_events.h"

namespace budvln::env::gen {

inline constexpr int kR2rMinWords = 20;
inline constexpr int kR2rMaxWords = 40;
inline constexpr int kRxrMinWords = 40;

enum class Style : uint8_t { kR2r = 0, kRxr = 1 };

struct Mention {
  int32_t object = -1;  // instance id
  int32_t sample = 0;   // PathAnalysis sample from which it is seen
};

struct Instruction {
  std::string text;
  Style style = Style::kR2r;
  std::vector<Mention> mentions;
};

Instruction WriteInstruction(const Scene& scene, const PathAnalysis& path, Style style, Rng* rng);

// Words of a text (tokens that are not punctuation).
int CountWords(const std::string& text);

// Lower-case tokens: runs of letters, digits and apostrophes, and every other
// non-space character on its own ("turn left." -> "turn", "left", ".").
std::vector<std::string> Tokenize(const std::string& text);

}  // namespace budvln::env::gen
