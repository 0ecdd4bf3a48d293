// The words of the instruction grammar: names of objects and rooms with
// synonyms, and the phrasings of each kind of step. Kept apart from the
// grammar (instructions.cc) so the vocabulary can be read in one place.
//
// Thread safety: pure functions and immutable tables.
#pragma once

#include <string>
#include <vector>

#include "core/rng.h"
#include "env/scene.h"

namespace budvln::env::gen {

// One of `options`, uniformly.
const std::string& PickPhrase(const std::vector<std::string>& options, Rng* rng);

// "the red sofa", "the couch", ...: the colour is always said unless
// `may_drop_color` (the category alone identifies it), and then sometimes not.
std::string ObjectName(const SceneObject& object, bool may_drop_color, Rng* rng);

// "the kitchen", "the living room", "the lounge", ...
std::string RoomName(const std::string& room_type, Rng* rng);

// "left" / "right" for a signed turn or side (+ is left).
const char* LeftRight(double sign);

// Phrase tables; "{}" stands for a direction ("left"), "{r}" a room name
// and "{o}" an object name.
struct Phrases {
  std::vector<std::string> turn, slight_turn, turn_around, turn_at_door, exit_room, enter_room,
      enter_hallway, pass, pass_side, toward, stop_at, stop_in, fillers;
  // Step-by-step (RxR-like) sentences.
  std::vector<std::string> rx_start, rx_start_with, rx_turn, rx_turn_around, rx_straight, rx_enter,
      rx_enter_hallway, rx_pass_side, rx_toward, rx_stop_at, rx_stop_in, rx_fillers;
};
const Phrases& GetPhrases();

// Replaces "{}" by `dir`, "{r}" by `room` and "{o}" by `object`.
std::string Fill(const std::string& phrase, const std::string& dir, const std::string& room,
                 const std::string& object);

}  // namespace budvln::env::gen
