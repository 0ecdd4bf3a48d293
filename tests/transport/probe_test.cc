// `budvln transport probe` lists the participants, runs and topics on a
// domain, and nothing of another domain.
#include <gtest/gtest.h>

#include <string>

#include "sample_records.h"
#include "shm_guard.h"
#include "testing.h"
#include "transport/transport.h"

namespace budvln::transport {
namespace {

TEST(Probe, ProbeListsParticipantsAndTopics) {
  testing::ShmGuard shm;
  const int domain = testing::FreshDomainId();
  TransportConfig config;
  config.domain_id = domain;
  config.profile = "loopback";
  auto learner = Transport::Create(config, "learner-under-probe");
  auto weights = learner->MakeWriter<Weights>(testing::kTestRun);
  auto rollouts = learner->MakeReader<Rollout>(testing::kTestRun);
  auto tasks = learner->MakeWriter<Task>(testing::kTestRun);
  auto actor = Transport::Create(config, "actor-under-probe");
  auto status = actor->MakeWriter<Status>(testing::kTestRun);
  auto waiting = Transport::Create(config, "waiting-actor");
  auto any_run = waiting->MakeReader<Control>(RunId{});
  const auto r = budvln::testing::RunBudvln(
      "transport probe --listen-ms 8000 --set transport.profile=loopback --set "
      "transport.domain_id=" +
      std::to_string(domain));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("learner-under-probe"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("budvln/weights"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("budvln/rollouts"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 run(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run " + testing::kTestRun.Hex() +
                       ": learner learner-under-probe; 1 actor(s): actor-under-probe"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1 actor(s) not yet bound to a run: waiting-actor"), std::string::npos)
      << r.out;
  // Another domain is empty.
  const auto other = budvln::testing::RunBudvln(
      "transport probe --listen-ms 500 --set transport.profile=loopback --set "
      "transport.domain_id=" +
      std::to_string(domain == 200 ? 1 : domain + 1));
  ASSERT_EQ(other.code, 0) << other.err;
  EXPECT_EQ(other.out.find("learner-under-probe"), std::string::npos) << other.out;
}

TEST(Probe, ProbeRejectsABadDomain) {
  const auto r = budvln::testing::RunBudvln("transport probe --set transport.domain_id=999");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("transport.domain_id"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace budvln::transport
