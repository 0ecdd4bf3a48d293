// The XML profiles (configs/dds/budvln.xml, built in) give every topic the
// QoS of topics.h and docs/design.md's table, and a bad profile choice is an Error.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "shm_guard.h"
#include "transport/internal/dds_adapter.h"
#include "transport/transport.h"

namespace budvln::transport {
namespace internal {
extern const char kBuiltinProfiles[];  // configs/dds/budvln.xml, built in
}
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

// The built-in profiles with the rollouts reader's max_samples changed to
// `max_samples`, written to a file; without `rollouts_reader`, that profile
// is left out altogether.
std::string OverrideFile(const std::string& name, int max_samples, bool rollouts_reader = true) {
  std::string xml = internal::kBuiltinProfiles;
  const std::string begin = "<data_reader profile_name=\"budvln_rollouts_reader\">";
  const size_t at = xml.find(begin);
  const size_t end = xml.find("</data_reader>", at);
  std::string reader = xml.substr(at, end - at);
  const std::string from = "<max_samples>4096</max_samples>";
  reader.replace(reader.find(from), from.size(),
                 "<max_samples>" + std::to_string(max_samples) + "</max_samples>");
  xml.replace(at, end - at, rollouts_reader ? reader : "<data_reader profile_name=\"unused\">");
  const auto path =
      std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << xml;
  return path.string();
}

// Profiles load once per process, so each override is read in a child
// process of its own (death tests, "threadsafe": the child re-runs only
// this test from a fresh start).
TEST(Profiles, AFileFromTheConfigReplacesTheBuiltInOnes) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string file = OverrideFile("profiles-config", 1234);
  EXPECT_EXIT(
      {
        const auto q = internal::ProfileQos(Spec(Topic::kRollouts), false, file);
        std::exit(q.max_samples == 1234 ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
  std::filesystem::remove(file);
}

TEST(Profiles, TheEnvironmentVariableReplacesTheBuiltInOnes) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string file = OverrideFile("profiles-env", 777);
  EXPECT_EXIT(
      {
        ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", file.c_str(), 1);
        const auto q = internal::ProfileQos(Spec(Topic::kRollouts), false, "");
        std::exit(q.max_samples == 777 ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
  std::filesystem::remove(file);
}

// Replaced, not merged: an override must define every profile (start from a
// copy of configs/dds/budvln.xml), and one it lacks is an Error naming it.
TEST(Profiles, AnOverrideLackingAProfileIsAnErrorNamingIt) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string file = OverrideFile("profiles-partial", 1, false);
  EXPECT_EXIT(
      {
        try {
          internal::ProfileQos(Spec(Topic::kRollouts), false, file);
        } catch (const Error& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(3);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(3), "budvln_rollouts_reader");
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace budvln::transport
