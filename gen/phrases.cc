#include "gen/phrases.h"

#include <map>

namespace budvln::env::gen {
namespace {

// How often a colour that is not needed for identification is left out.
constexpr double kDropColorChance = 0.3;

const std::map<std::string, std::vector<std::string>>& ObjectWords() {
  static const auto* m = new std::map<std::string, std::vector<std::string>>{
      {"armchair", {"armchair", "easy chair"}},
      {"bathtub", {"bathtub", "tub", "bath"}},
      {"bed", {"bed"}},
      {"bench", {"bench"}},
      {"bookshelf", {"bookshelf", "bookcase", "shelf"}},
      {"cabinet", {"cabinet", "cupboard", "sideboard"}},
      {"chair", {"chair"}},
      {"coffee_table", {"coffee table"}},
      {"counter", {"counter", "kitchen counter"}},
      {"desk", {"desk"}},
      {"dining_table", {"dining table", "table"}},
      {"dresser", {"dresser", "chest of drawers"}},
      {"fireplace", {"fireplace"}},
      {"fridge", {"fridge", "refrigerator"}},
      {"lamp", {"lamp", "floor lamp", "standing lamp"}},
      {"mirror", {"mirror"}},
      {"nightstand", {"nightstand", "bedside table"}},
      {"painting", {"painting", "picture", "artwork"}},
      {"piano", {"piano"}},
      {"plant", {"plant", "potted plant", "house plant"}},
      {"sink", {"sink"}},
      {"sofa", {"sofa", "couch"}},
      {"stove", {"stove", "oven"}},
      {"toilet", {"toilet"}},
      {"tv", {"tv", "television"}},
      {"wardrobe", {"wardrobe", "closet"}},
      {"washing_machine", {"washing machine", "washer"}},
  };
  return *m;
}

const std::map<std::string, std::vector<std::string>>& RoomWords() {
  static const auto* m = new std::map<std::string, std::vector<std::string>>{
      {"hallway", {"hallway", "hall", "corridor", "passage"}},
      {"living_room", {"living room", "lounge", "family room"}},
      {"kitchen", {"kitchen"}},
      {"bedroom", {"bedroom"}},
      {"bathroom", {"bathroom", "restroom"}},
      {"dining_room", {"dining room", "dining area"}},
      {"office", {"office", "study", "home office"}},
  };
  return *m;
}

std::string Words(const std::string& id) {
  std::string s = id;
  for (char& c : s) {
    if (c == '_') c = ' ';
  }
  return s;
}

}  // namespace

const std::string& PickPhrase(const std::vector<std::string>& options, Rng* rng) {
  return options[rng->UniformInt(options.size())];
}

std::string ObjectName(const SceneObject& object, bool may_drop_color, Rng* rng) {
  auto it = ObjectWords().find(object.category);
  const std::string noun =
      it == ObjectWords().end() ? Words(object.category) : PickPhrase(it->second, rng);
  if (may_drop_color && rng->Bernoulli(kDropColorChance)) return "the " + noun;
  return "the " + object.color + " " + noun;
}

std::string RoomName(const std::string& room_type, Rng* rng) {
  auto it = RoomWords().find(room_type);
  return "the " + (it == RoomWords().end() ? Words(room_type) : PickPhrase(it->second, rng));
}

const char* LeftRight(double sign) { return sign > 0 ? "left" : "right"; }

std::string Fill(const std::string& phrase, const std::string& dir, const std::string& room,
                 const std::string& object) {
  std::string out;
  for (size_t i = 0; i < phrase.size(); ++i) {
    if (phrase.compare(i, 2, "{}") == 0) {
      out += dir, ++i;
    } else if (phrase.compare(i, 3, "{r}") == 0) {
      out += room, i += 2;
    } else if (phrase.compare(i, 3, "{o}") == 0) {
      out += object, i += 2;
    } else {
      out += phrase[i];
    }
  }
  return out;
}

const Phrases& GetPhrases() {
  static const auto* p = new Phrases{
      // turn
      {"turn {}", "take a {}", "make a {}", "go {}", "turn {}", "hang a {}", "turn to your {}"},
      // slight_turn
      {"bear {}", "veer slightly {}", "turn slightly {}"},
      // turn_around
      {"turn around", "turn around", "turn back"},
      // turn_at_door
      {"turn {} at the doorway", "turn {} through the door", "take a {} at the door"},
      // exit_room
      {"exit {r}", "walk out of {r}", "leave {r}", "go out of {r}", "head out of {r}",
       "get out of {r}"},
      // enter_room
      {"go into {r}", "enter {r}", "walk into {r}", "head into {r}", "step into {r}",
       "proceed into {r}", "make your way into {r}"},
      // enter_hallway
      {"go into {r}", "step out into {r}", "walk down {r}", "head down {r}"},
      // pass
      {"walk past {o}", "go past {o}", "pass {o}", "continue past {o}", "walk by {o}",
       "move past {o}", "head past {o}"},
      // pass_side
      {"walk past {o} on your {}", "pass {o} on your {}", "go by {o} on your {}"},
      // toward
      {"walk towards {o}", "head toward {o}", "go straight toward {o}"},
      // stop_at
      {"stop next to {o}", "stop in front of {o}", "wait by {o}", "stop beside {o}",
       "stop right by {o}", "halt next to {o}", "wait beside {o}", "come to a stop next to {o}",
       "stop when you reach {o}", "stop near {o}"},
      // stop_in
      {"stop in {r}", "wait in {r}", "stop once you are inside {r}", "stop just inside {r}",
       "come to a stop in {r}", "stop as soon as you enter {r}"},
      // fillers
      {"walk straight ahead", "keep going straight", "continue forward", "keep walking",
       "proceed forward", "move ahead", "go straight", "walk a few steps"},
      // rx_start
      {"You are starting in {r}.", "You begin in {r}.", "You are standing in {r}."},
      // rx_start_with
      {"You are starting in {r}, with {o} on your {}.", "You begin in {r}; {o} is on your {}.",
       "You are standing in {r}, and {o} is to your {}."},
      // rx_turn
      {"Turn to your {}.", "Now turn {}.", "Make a {} turn here.", "Turn {} and keep walking."},
      // rx_turn_around
      {"Turn around until the way ahead is clear.", "First turn all the way around.",
       "Turn around so that you face the other way."},
      // rx_straight
      {"Walk straight ahead.", "Start by walking forward.", "Go straight ahead."},
      // rx_enter
      {"Walk through the doorway into {r}.", "Go through the door and into {r}.",
       "Keep going until you are inside {r}.", "Step through the opening into {r}."},
      // rx_enter_hallway
      {"Go out through the doorway into {r}.", "Step into {r} and walk along it.",
       "You are now in {r}; keep walking down it."},
      // rx_pass_side
      {"Keep walking, passing {o} on your {}.", "You will see {o} on your {}; walk past it.",
       "Continue past {o}, which is on your {}."},
      // rx_toward
      {"Walk straight toward {o}.", "Head for {o} that is in front of you.",
       "Go forward in the direction of {o}."},
      // rx_stop_at
      {"Stop right next to {o}; that is where you should wait.",
       "Your goal is beside {o}, so stop there.", "Walk up to {o} and stop in front of it.",
       "Stop when you are standing next to {o}. You are done."},
      // rx_stop_in
      {"Stop once you are a few steps inside {r}. You are done.",
       "Wait in {r}, a little past the doorway.", "Your goal is inside {r}; stop there."},
      // rx_fillers
      {"Keep walking straight.", "Continue forward for a few steps.", "Keep going."},
  };
  return *p;
}

}  // namespace budvln::env::gen
