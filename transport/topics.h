// The five topics of docs/design.md "Transport" and the semantics both
// implementations (Fast DDS and the in-memory twin) give them.
//
// | topic    | from -> to        | reliability  | history            | durability      |
// |----------|-------------------|--------------|--------------------|-----------------|
// | tasks    | learner -> actors | reliable     | keep-all, bounded  | volatile        |
// | rollouts | actors -> learner | reliable     | keep-all, bounded  | volatile        |
// | weights  | learner -> actors | reliable     | keep-last 1        | transient-local |
// | status   | actors -> learner | best-effort  | keep-last          | volatile        |
// | control  | learner -> actors | reliable     | keep-last          | transient-local |
//
// Keep-all topics give back-pressure: a writer may be at most `depth`
// messages ahead of each matched reader (messages the reader has not taken);
// beyond that a write blocks, and returns WriteResult::kTimeout at its
// deadline; nothing is dropped silently. Keep-last topics never block: a slow reader sees the
// newest `depth` messages. Transient-local topics hand a late-joining reader
// the newest `depth` messages its writers still hold.
//
// With Fast DDS the QoS comes from the XML profiles of configs/dds/ (named in
// the spec); tests/transport checks that those profiles agree with this table.
// A message larger than one chunk travels as several DDS samples, so the
// DDS history depths in the XML are counted in chunks, the ones here in
// messages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/records.h"

namespace budvln::transport {

enum class Topic : uint8_t { kTasks = 0, kRollouts = 1, kWeights = 2, kStatus = 3, kControl = 4 };
inline constexpr int kNumTopics = 5;

// Fields in reading order (designated initializers follow it); a few
// instances, so the padding does not matter.
struct TopicSpec {  // NOLINT(clang-analyzer-optin.performance.Padding)
  Topic topic;
  std::string_view name;  // the DDS topic name, e.g. "budvln/rollouts"
  bool reliable;
  bool keep_all;  // else keep-last
  int depth;      // keep-last: messages a reader keeps; keep-all: window per writer-reader pair
  bool transient_local;
  bool big_chunks;           // DDS: 1 MiB chunks (else 16 KiB)
  size_t max_message_bytes;  // a larger message is refused by writers and readers
  std::string_view profile;  // XML profile base name: <profile>_writer / <profile>_reader
};

const TopicSpec& Spec(Topic topic);
std::string_view TopicName(Topic topic);

// The record each topic carries: TopicOf<Rollout>::kTopic == Topic::kRollouts.
template <typename R>
struct TopicOf;
template <>
struct TopicOf<Task> {
  static constexpr Topic kTopic = Topic::kTasks;
};
template <>
struct TopicOf<Rollout> {
  static constexpr Topic kTopic = Topic::kRollouts;
};
template <>
struct TopicOf<Weights> {
  static constexpr Topic kTopic = Topic::kWeights;
};
template <>
struct TopicOf<Status> {
  static constexpr Topic kTopic = Topic::kStatus;
};
template <>
struct TopicOf<Control> {
  static constexpr Topic kTopic = Topic::kControl;
};

}  // namespace budvln::transport
