#include "transport/topics.h"

#include "core/error.h"

namespace budvln::transport {
namespace {

constexpr size_t kKiB = 1024, kMiB = 1024 * 1024;

// Keep-all depths bound how many messages a writer may be ahead of each
// reader (credits over DDS, internal/flow_control.h); keep-last depths are
// what a reader keeps. configs/dds/budvln.xml agrees (in chunks).
constexpr TopicSpec kSpecs[kNumTopics] = {
    {Topic::kTasks, "budvln/tasks", true, true, 64, false, false, 64 * kKiB, "budvln_tasks"},
    {Topic::kRollouts, "budvln/rollouts", true, true, 8, false, true, 64 * kMiB, "budvln_rollouts"},
    {Topic::kWeights, "budvln/weights", true, false, 1, true, true, 32 * kMiB, "budvln_weights"},
    {Topic::kStatus, "budvln/status", false, false, 64, false, false, 16 * kKiB, "budvln_status"},
    {Topic::kControl, "budvln/control", true, false, 4, true, false, 16 * kKiB, "budvln_control"},
};

}  // namespace

const TopicSpec& Spec(Topic topic) {
  const int i = static_cast<int>(topic);
  BUDVLN_CHECK(i >= 0 && i < kNumTopics) << "topic " << i;
  return kSpecs[i];
}

std::string_view TopicName(Topic topic) { return Spec(topic).name; }

}  // namespace budvln::transport
