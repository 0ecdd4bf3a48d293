// The XML profiles (configs/dds/budvln.xml, built in) give every topic the
// QoS of topics.h and DESIGN.md's table, and a bad profile choice is an Error.
#include <gtest/gtest.h>

#include "shm_guard.h"
#include "transport/internal/dds_adapter.h"
#include "transport/transport.h"

namespace budvln::transport {
namespace {

TEST(Profiles, AgreeWithTheTopicTable) {
  testing::ShmGuard shm;
  for (int t = 0; t < kNumTopics; ++t) {
    const TopicSpec& spec = Spec(static_cast<Topic>(t));
    for (const bool writer : {true, false}) {
      SCOPED_TRACE(std::string(spec.name) + (writer ? " writer" : " reader"));
      const internal::EndpointQos q = internal::ProfileQos(spec, writer, "");
      EXPECT_EQ(q.reliable, spec.reliable);
      EXPECT_EQ(q.keep_all, spec.keep_all);
      EXPECT_EQ(q.transient_local, spec.transient_local);
      // Data-sharing everywhere but on the tasks topic: small samples gain
      // nothing from it, and a data-sharing reader that matches while its
      // writer is writing can be left with nothing, never acknowledging, so
      // the keep-all history fills (the learner hung on the tasks topic).
      EXPECT_EQ(q.data_sharing, spec.topic != Topic::kTasks);
      const int chunk = spec.big_chunks ? (1 << 20) : (16 << 10);
      if (spec.keep_all) {
        // A reader history never fills (flow_control.h): room for 64 writers'
        // windows of one-chunk messages.
        if (!writer) {
          EXPECT_GE(q.max_samples, 64 * spec.depth);
        }
      } else {
        // Keep-last depth in chunks holds `depth` messages of the largest size.
        const size_t chunks_per_message = (spec.max_message_bytes + chunk - 1) / chunk;
        EXPECT_GE(static_cast<size_t>(q.depth), spec.depth * chunks_per_message);
      }
    }
  }
}

TEST(Profiles, UnknownChoicesAreErrors) {
  TransportConfig c;
  c.profile = "lan";
  EXPECT_THROW(Transport::Create(c), Error);
  c.profile = "loopback";
  c.backend = "zeromq";
  EXPECT_THROW(Transport::Create(c), Error);
  c.backend = "dds";
  c.domain_id = 233;
  EXPECT_THROW(Transport::Create(c), Error);
}

}  // namespace
}  // namespace budvln::transport
