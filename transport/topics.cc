#include "transport/topics.h"

#include "core/error.h"

namespace budvln::transport {
namespace {

constexpr size_t kKiB = 1024, kMiB = 1024 * 1024;

// Depths of keep-all topics bound the queue between a writer and a reader
// (the DDS writer history plus the reader history); see configs/dds/budvln.xml.
constexpr TopicSpec kSpecs[kNumTopics] = {
    {Topic::kTasks, "budvln/tasks", true, true, 256, false, false, 64 * kKiB, "budvln_tasks"},
    {Topic::kRollouts, "budvln/rollouts", true, true, 32, false, true, 64 * kMiB,
     "budvln_rollouts"},
    {Topic::kWeights, "budvln/weights", true, false, 1, true, true, 32 * kMiB, "budvln_weights"},
    {Topic::kStatus, "budvln/status", false, false, 64, false, false, 64 * kKiB, "budvln_status"},
    {Topic::kControl, "budvln/control", true, false, 4, true, false, 64 * kKiB, "budvln_control"},
};

}  // namespace

const TopicSpec& Spec(Topic topic) {
  const int i = static_cast<int>(topic);
  BUDVLN_CHECK(i >= 0 && i < kNumTopics) << "topic " << i;
  return kSpecs[i];
}

std::string_view TopicName(Topic topic) { return Spec(topic).name; }

}  // namespace budvln::transport
