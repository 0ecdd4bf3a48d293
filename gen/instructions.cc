#include "gen/instructions.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "gen/phrases.h"

namespace budvln::env::gen {
namespace {

constexpr double kTurnAroundAngle = 2.356;  // 135 degrees
constexpr double kStartTurnAngle = 0.785;   // 45 degrees: smaller start turns are "walk forward"
constexpr double kSlightTurnAngle = 1.047;  // 60 degrees: smaller turns are "bear left"
// A turn this many samples before a room entry is said with it ("turn left into ...").
constexpr int kTurnIntoSamples = 4;
constexpr int kMaxFillers = 6;
// R2R-style lengths are drawn around R2R's mean (about 29 words).
constexpr double kR2rTargetWords = 30;
constexpr double kR2rTargetSpread = 5;

// Removal order when an R2R instruction is too long: lower goes first.
enum Priority : int { kFiller = 0, kTurnClause = 1, kLandmark = 2, kRoom = 3, kRequired = 9 };

struct Clause {
  std::string text;
  int priority = kRequired;
  int32_t sample = 0;
  std::vector<Mention> mentions;
};

std::string Name(const Scene& scene, int32_t id, Rng* rng) {
  return ObjectName(scene.objects[id], CategoryUnique(scene, id), rng);
}

std::string RoomOf(const Scene& scene, int32_t room, Rng* rng) {
  return RoomName(scene.rooms[room].type, rng);
}

// The name of a room entered; one of several rooms of its type is told
// apart by a landmark ("the bedroom with the blue bed"), added to *mentions.
std::string EnteredRoom(const Scene& scene, const PathEvent& e, Rng* rng,
                        std::vector<Mention>* mentions) {
  std::string name = RoomOf(scene, e.room, rng);
  if (e.object >= 0) {
    name += " with " + ObjectName(scene.objects[e.object], /*may_drop_color=*/false, rng);
    mentions->push_back({e.object, e.seen_from});
  }
  return name;
}

bool IsHallway(const Scene& scene, int32_t room) { return scene.rooms[room].type == "hallway"; }

void Capitalize(std::string* s) {
  if (!s->empty()) (*s)[0] = static_cast<char>(std::toupper(static_cast<unsigned char>((*s)[0])));
}

// Joins clauses into sentences of one or two clauses; the last clause (the
// stop) is its own sentence.
std::string Join(const std::vector<Clause>& clauses, Rng* rng) {
  static const std::vector<std::string> kJoiners{" and ", ", then ", " and then ", ", and ",
                                                 ", after that "};
  std::string out;
  size_t i = 0;
  while (i < clauses.size()) {
    std::string sentence = clauses[i].text;
    const bool last = i + 1 == clauses.size();
    if (!last && i + 2 < clauses.size() && rng->Bernoulli(0.6)) {
      sentence += PickPhrase(kJoiners, rng) + clauses[i + 1].text;
      ++i;
    }
    ++i;
    Capitalize(&sentence);
    if (!out.empty()) out += ' ';
    out += sentence + ".";
  }
  return out;
}

Instruction Finish(std::string text, Style style, const std::vector<Clause>& clauses) {
  Instruction ins;
  ins.text = std::move(text);
  ins.style = style;
  for (const Clause& c : clauses) {
    ins.mentions.insert(ins.mentions.end(), c.mentions.begin(), c.mentions.end());
  }
  return ins;
}

Clause PassClause(const Scene& scene, const PathEvent& e, Rng* rng) {
  const Phrases& ph = GetPhrases();
  Clause c;
  c.priority = kLandmark;
  c.sample = e.sample;
  c.mentions.push_back({e.object, e.sample});
  const std::string name = Name(scene, e.object, rng);
  if (e.side == 0) {
    c.text = Fill(PickPhrase(ph.toward, rng), "", "", name);
  } else if (rng->Bernoulli(0.5)) {
    c.text = Fill(PickPhrase(ph.pass_side, rng), LeftRight(e.side), "", name);
  } else {
    c.text = Fill(PickPhrase(ph.pass, rng), "", "", name);
  }
  return c;
}

std::string TurnText(const PathEvent& e, Rng* rng) {
  const Phrases& ph = GetPhrases();
  const double a = std::abs(e.turn);
  if (a >= kTurnAroundAngle) return PickPhrase(ph.turn_around, rng);
  if (e.at_door) return Fill(PickPhrase(ph.turn_at_door, rng), LeftRight(e.turn), "", "");
  if (a < kSlightTurnAngle) return Fill(PickPhrase(ph.slight_turn, rng), LeftRight(e.turn), "", "");
  return Fill(PickPhrase(ph.turn, rng), LeftRight(e.turn), "", "");
}

Instruction WriteR2r(const Scene& scene, const PathAnalysis& path, Rng* rng) {
  const Phrases& ph = GetPhrases();
  const auto& ev = path.events;
  std::vector<Clause> clauses;
  // Start: an initial turn; leaving the start room is said with the first
  // room entry, after the landmarks passed on the way out.
  const PathEvent& start = ev.front();
  std::string first;
  if (std::abs(start.turn) >= kTurnAroundAngle) {
    first = PickPhrase(ph.turn_around, rng);
  } else if (std::abs(start.turn) >= kStartTurnAngle) {
    first = Fill(PickPhrase(ph.turn, rng), LeftRight(start.turn), "", "");
  }
  if (!first.empty()) clauses.push_back({first, kRequired, 0, {}});
  bool exited = false;

  for (size_t i = 1; i + 1 < ev.size(); ++i) {
    const PathEvent& e = ev[i];
    if (e.kind == PathEvent::kTurn) {
      // Said together with a room entry that follows right after it.
      if (i + 1 < ev.size() && ev[i + 1].kind == PathEvent::kEnterRoom &&
          ev[i + 1].sample - e.sample <= kTurnIntoSamples && std::abs(e.turn) < kTurnAroundAngle) {
        continue;
      }
      clauses.push_back({TurnText(e, rng), kTurnClause, e.sample, {}});
    } else if (e.kind == PathEvent::kEnterRoom) {
      std::vector<Mention> mentions;
      const std::string room = EnteredRoom(scene, e, rng, &mentions);
      std::string text;
      const PathEvent& prev = ev[i - 1];
      if (prev.kind == PathEvent::kTurn && e.sample - prev.sample <= kTurnIntoSamples &&
          std::abs(prev.turn) < kTurnAroundAngle) {
        text = "turn " + std::string(LeftRight(prev.turn)) + " into " + room;
      } else {
        text = Fill(PickPhrase(IsHallway(scene, e.room) ? ph.enter_hallway : ph.enter_room, rng),
                    "", room, "");
      }
      int priority = kRoom;
      if (!exited) {
        exited = true;
        priority = kRequired;
        text = fmt::format(
            "{} and {}",
            Fill(PickPhrase(ph.exit_room, rng), "", RoomOf(scene, start.room, rng), ""), text);
      }
      clauses.push_back({text, priority, e.sample, mentions});
    } else if (e.kind == PathEvent::kPassLandmark) {
      clauses.push_back(PassClause(scene, e, rng));
    }
  }
  // The last room entry is needed to find the goal room.
  for (auto it = clauses.rbegin(); it != clauses.rend(); ++it) {
    if (it->priority == kRoom) {
      it->priority = kRequired;
      break;
    }
  }
  const PathEvent& stop = ev.back();
  Clause stop_clause;
  stop_clause.sample = stop.sample;
  if (stop.object >= 0) {
    stop_clause.text = Fill(PickPhrase(ph.stop_at, rng), "", "", Name(scene, stop.object, rng));
    stop_clause.mentions.push_back({stop.object, stop.sample});
  } else {
    stop_clause.text = Fill(PickPhrase(ph.stop_in, rng), "", RoomOf(scene, stop.room, rng), "");
  }

  // Fit the length: drop the least important clauses, or add more landmarks
  // and then fillers.
  auto text_of = [&](std::vector<Clause> body, uint64_t join_seed) {
    body.push_back(stop_clause);
    Rng join(join_seed);
    return Join(body, &join);
  };
  const uint64_t join_seed = rng->Next();
  auto words = [&]() { return CountWords(text_of(clauses, join_seed)); };
  const int target = static_cast<int>(
      std::clamp(std::lround(kR2rTargetWords + kR2rTargetSpread * rng->Normal()),
                 static_cast<int64_t>(kR2rMinWords), static_cast<int64_t>(kR2rMaxWords)));
  while (words() > target) {
    auto victim =
        std::min_element(clauses.begin(), clauses.end(),
                         [](const Clause& a, const Clause& b) { return a.priority < b.priority; });
    if (victim == clauses.end() || victim->priority == kRequired) break;
    clauses.erase(victim);
  }
  for (const PathEvent& e : path.extra_landmarks) {
    if (words() >= kR2rMinWords) break;
    Clause c = PassClause(scene, e, rng);
    auto at = std::find_if(clauses.begin(), clauses.end(),
                           [&](const Clause& x) { return x.sample > e.sample; });
    clauses.insert(at, c);
    if (words() > kR2rMaxWords)
      clauses.erase(std::find_if(clauses.begin(), clauses.end(), [&](const Clause& x) {
        return x.sample == c.sample && x.text == c.text;
      }));
  }
  for (int f = 0; f < kMaxFillers && words() < kR2rMinWords; ++f) {
    const size_t at = clauses.empty() ? 0 : rng->UniformInt(clauses.size() + 1);
    const int32_t sample = at < clauses.size() ? clauses[at].sample : stop.sample;
    clauses.insert(clauses.begin() + static_cast<std::ptrdiff_t>(at),
                   Clause{PickPhrase(ph.fillers, rng), kFiller, sample, {}});
  }
  std::vector<Clause> all = clauses;
  all.push_back(stop_clause);
  return Finish(text_of(clauses, join_seed), Style::kR2r, all);
}

Instruction WriteRxr(const Scene& scene, const PathAnalysis& path, Rng* rng) {
  const Phrases& ph = GetPhrases();
  const auto& ev = path.events;
  std::vector<Clause> sentences;
  const PathEvent& start = ev.front();
  const std::string start_room = RoomOf(scene, start.room, rng);
  if (start.object >= 0 && start.side != 0) {
    sentences.push_back({Fill(PickPhrase(ph.rx_start_with, rng), LeftRight(start.side), start_room,
                              Name(scene, start.object, rng)),
                         kRequired,
                         0,
                         {{start.object, 0}}});
  } else {
    sentences.push_back({Fill(PickPhrase(ph.rx_start, rng), "", start_room, ""), kRequired, 0, {}});
  }
  if (std::abs(start.turn) >= kTurnAroundAngle) {
    sentences.push_back({PickPhrase(ph.rx_turn_around, rng), kRequired, 0, {}});
  } else if (std::abs(start.turn) >= kStartTurnAngle) {
    sentences.push_back(
        {Fill(PickPhrase(ph.rx_turn, rng), LeftRight(start.turn), "", ""), kRequired, 0, {}});
  } else {
    sentences.push_back({PickPhrase(ph.rx_straight, rng), kRequired, 0, {}});
  }
  std::vector<PathEvent> events(ev.begin() + 1, ev.end() - 1);
  events.insert(events.end(), path.extra_landmarks.begin(), path.extra_landmarks.end());
  std::stable_sort(events.begin(), events.end(),
                   [](const PathEvent& a, const PathEvent& b) { return a.sample < b.sample; });
  for (const PathEvent& e : events) {
    if (e.kind == PathEvent::kPassLandmark && e.object == start.object) continue;
    Clause c;
    c.sample = e.sample;
    if (e.kind == PathEvent::kTurn) {
      c.text = std::abs(e.turn) >= kTurnAroundAngle
                   ? PickPhrase(ph.rx_turn_around, rng)
                   : Fill(PickPhrase(ph.rx_turn, rng), LeftRight(e.turn), "", "");
    } else if (e.kind == PathEvent::kEnterRoom) {
      c.text = Fill(PickPhrase(IsHallway(scene, e.room) ? ph.rx_enter_hallway : ph.rx_enter, rng),
                    "", EnteredRoom(scene, e, rng, &c.mentions), "");
    } else {
      const std::string name = Name(scene, e.object, rng);
      c.text = e.side == 0 ? Fill(PickPhrase(ph.rx_toward, rng), "", "", name)
                           : Fill(PickPhrase(ph.rx_pass_side, rng), LeftRight(e.side), "", name);
      c.mentions.push_back({e.object, e.sample});
    }
    sentences.push_back(c);
  }
  const PathEvent& stop = ev.back();
  Clause s;
  s.sample = stop.sample;
  if (stop.object >= 0) {
    s.text = Fill(PickPhrase(ph.rx_stop_at, rng), "", "", Name(scene, stop.object, rng));
    s.mentions.push_back({stop.object, stop.sample});
  } else {
    s.text = Fill(PickPhrase(ph.rx_stop_in, rng), "", RoomOf(scene, stop.room, rng), "");
  }
  auto join = [&]() {
    std::string out;
    for (const Clause& c : sentences) out += (out.empty() ? "" : " ") + c.text;
    return out + " " + s.text;
  };
  for (int f = 0; f < kMaxFillers && CountWords(join()) < kRxrMinWords; ++f) {
    const size_t at = 1 + rng->UniformInt(sentences.size());
    sentences.insert(sentences.begin() + static_cast<std::ptrdiff_t>(at),
                     Clause{PickPhrase(ph.rx_fillers, rng), kFiller, 0, {}});
  }
  std::vector<Clause> all = sentences;
  all.push_back(s);
  return Finish(join(), Style::kRxr, all);
}

}  // namespace

Instruction WriteInstruction(const Scene& scene, const PathAnalysis& path, Style style, Rng* rng) {
  return style == Style::kR2r ? WriteR2r(scene, path, rng) : WriteRxr(scene, path, rng);
}

std::vector<std::string> Tokenize(const std::string& text) {
  std::vector<std::string> out;
  std::string word;
  auto flush = [&]() {
    if (!word.empty()) out.push_back(word), word.clear();
  };
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || ch == '\'') {
      word += static_cast<char>(std::tolower(c));
    } else {
      flush();
      if (!std::isspace(c)) out.push_back(std::string(1, ch));
    }
  }
  flush();
  return out;
}

int CountWords(const std::string& text) {
  int n = 0;
  for (const std::string& t : Tokenize(text)) {
    if (std::isalnum(static_cast<unsigned char>(t[0]))) ++n;
  }
  return n;
}

}  // namespace budvln::env::gen
