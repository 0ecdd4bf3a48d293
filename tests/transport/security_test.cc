// DDS Security (transport/security.h) over Fast DDS on loopback: a run's
// identities talk; an intruder with its own CA is never matched, cannot
// inject rollouts and cannot read weights; an actor identity cannot publish
// weights; a revoked identity is refused.
#include "transport/security.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <thread>

#include "core/error.h"
#include "core/run_dir.h"
#include "sample_records.h"
#include "shm_guard.h"
#include "testing.h"
#include "transport/transport.h"

namespace budvln::transport {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

constexpr milliseconds kMatch(8000);    // handshakes take longer than plain discovery
constexpr milliseconds kSilence(1500);  // how long "nothing matches" is watched

class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dirs_ = new budvln::testing::TempDir();
    InitSecurity({.dir = Run().string(), .actors = 2});
    InitSecurity({.dir = Intruder().string(), .actors = 1});
  }
  static void TearDownTestSuite() {
    delete dirs_;
    dirs_ = nullptr;
  }
  static fs::path Run() { return dirs_->path() / "run"; }
  static fs::path Intruder() { return dirs_->path() / "intruder"; }

  std::unique_ptr<Transport> Make(const fs::path& dir, const std::string& identity) {
    TransportConfig c;
    c.backend = "dds";
    c.domain_id = domain_;
    c.profile = "loopback";
    c.security = IdentityFiles({.enabled = true, .dir = dir.string()}, identity);
    return Transport::Create(c, identity);
  }

  testing::ShmGuard shm_;
  const int domain_ = testing::FreshDomainId();
  static inline budvln::testing::TempDir* dirs_ = nullptr;
};

TEST_F(SecurityTest, InitKeepsPrivateKeysPrivate) {
  for (const fs::path& key :
       {Run() / "private" / "ca.key", Run() / "identities" / "actor-1" / "key.pem",
        Run() / "identities" / "learner" / "key.pem"}) {
    struct stat st {};
    ASSERT_EQ(::stat(key.c_str(), &st), 0) << key;
    EXPECT_EQ(st.st_mode & 0777, 0600u) << key;
    struct stat parent {};
    ASSERT_EQ(::stat(key.parent_path().c_str(), &parent), 0);
    EXPECT_EQ(parent.st_mode & 0777, 0700u) << key.parent_path();
  }
  EXPECT_THROW(InitSecurity({.dir = Run().string(), .actors = 1}), Error);  // no overwrite
}

TEST_F(SecurityTest, TheRunsIdentitiesExchangeEveryTopic) {
  auto learner = Make(Run(), "learner");
  auto actor = Make(Run(), "actor-1");
  auto weights = learner->MakeWriter<Weights>(testing::kTestRun);
  auto weights_in = actor->MakeReader<Weights>(testing::kTestRun);
  auto rollouts = actor->MakeWriter<Rollout>(testing::kTestRun);
  auto rollouts_in = learner->MakeReader<Rollout>(testing::kTestRun);
  ASSERT_TRUE(weights->WaitForReaders(1, After(kMatch)));
  ASSERT_TRUE(rollouts->WaitForReaders(1, After(kMatch)));
  Rng rng(3);
  const Weights w = testing::MakeWeights(&rng, 1000, 1);
  ASSERT_EQ(weights->Write(w, After(kMatch)), WriteResult::kOk);
  Weights got;
  ASSERT_EQ(weights_in->Take(&got, After(kMatch)), ReadResult::kOk);
  EXPECT_TRUE(testing::Same(w, got));
  const Rollout r = testing::MakeRollout(&rng, ObsKind::kPixels, 2, 5);
  ASSERT_EQ(rollouts->Write(r, After(kMatch)), WriteResult::kOk);
  Rollout got_r;
  ASSERT_EQ(rollouts_in->Take(&got_r, After(kMatch)), ReadResult::kOk);
  EXPECT_TRUE(testing::Same(r, got_r));
}

TEST_F(SecurityTest, AnIntruderWithItsOwnCaIsNeverMatched) {
  auto learner = Make(Run(), "learner");
  auto weights = learner->MakeWriter<Weights>(testing::kTestRun);
  auto rollouts_in = learner->MakeReader<Rollout>(testing::kTestRun);
  // Its own CA signs its certificate, governance and permissions: all valid
  // to itself, none to the run.
  auto intruder = Make(Intruder(), "actor-1");
  auto fake = intruder->MakeWriter<Rollout>(testing::kTestRun);
  auto spy = intruder->MakeReader<Weights>(testing::kTestRun);
  // A legitimate actor joins meanwhile: the run works while the intruder is there.
  auto actor = Make(Run(), "actor-1");
  auto weights_in = actor->MakeReader<Weights>(testing::kTestRun);
  ASSERT_TRUE(weights->WaitForReaders(1, After(kMatch)));
  std::this_thread::sleep_for(kSilence);
  EXPECT_EQ(weights->MatchedReaders(), 1) << "the intruder's reader matched the weights";
  EXPECT_EQ(fake->MatchedReaders(), 0) << "the intruder's writer matched the rollouts";
  Rng rng(5);
  ASSERT_EQ(weights->Write(testing::MakeWeights(&rng, 100, 1), After(kMatch)), WriteResult::kOk);
  Weights got;
  EXPECT_EQ(weights_in->Take(&got, After(kMatch)), ReadResult::kOk);
  EXPECT_EQ(spy->Take(&got, After(kSilence)), ReadResult::kTimeout) << "the intruder read weights";
  // Its rollouts reach nobody (keep-all with no matched reader: dropped).
  fake->Write(testing::MakeRollout(&rng, ObsKind::kFeatures, 1, 3), After(milliseconds(200)));
  Rollout r;
  EXPECT_EQ(rollouts_in->Take(&r, After(kSilence)), ReadResult::kTimeout);
}

TEST_F(SecurityTest, AnActorIdentityMayNotPublishWeights) {
  auto actor = Make(Run(), "actor-1");
  try {
    auto w = actor->MakeWriter<Weights>(testing::kTestRun);
    FAIL() << "an actor identity created a weights writer";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("budvln/weights"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not granted"), std::string::npos) << e.what();
  }
  // Nor may the learner publish rollouts.
  auto learner = Make(Run(), "learner");
  EXPECT_THROW(learner->MakeWriter<Rollout>(testing::kTestRun), Error);
}

TEST_F(SecurityTest, ARevokedIdentityIsRefused) {
  // Material of its own, so the other tests keep actor-2.
  const fs::path dir = dirs_->path() / "revoked";
  InitSecurity({.dir = dir.string(), .actors = 2});
  const std::string kept_permissions = ReadFile(dir / "permissions.p7s");
  const std::string kept_crl = ReadFile(dir / "crl.pem");
  RevokeIdentity(dir.string(), "actor-2");
  EXPECT_NE(ReadFile(dir / "permissions.p7s"), kept_permissions);
  EXPECT_EQ(ReadFile(dir / "permissions.xml").find("CN=actor-2"), std::string::npos);
  auto learner = Make(dir, "learner");
  auto weights = learner->MakeWriter<Weights>(testing::kTestRun);
  // actor-2 still holds its certificate, the old signed permissions and the
  // old CRL: to itself it is valid.
  budvln::testing::WriteText(dir / "permissions_old.p7s", kept_permissions);
  budvln::testing::WriteText(dir / "crl_old.pem", kept_crl);
  TransportConfig c;
  c.backend = "dds";
  c.domain_id = domain_;
  c.profile = "loopback";
  c.security = IdentityFiles({.enabled = true, .dir = dir.string()}, "actor-2");
  c.security->permissions = (dir / "permissions_old.p7s").string();
  c.security->crl = (dir / "crl_old.pem").string();
  auto revoked = Transport::Create(c, "actor-2");
  auto spy = revoked->MakeReader<Weights>(testing::kTestRun);
  auto actor = Make(dir, "actor-1");
  auto weights_in = actor->MakeReader<Weights>(testing::kTestRun);
  ASSERT_TRUE(weights->WaitForReaders(1, After(kMatch)));
  std::this_thread::sleep_for(kSilence);
  EXPECT_EQ(weights->MatchedReaders(), 1) << "the revoked identity matched";
  // With the new CRL it cannot even start.
  EXPECT_THROW(Make(dir, "actor-2"), Error);
  EXPECT_THROW(RevokeIdentity(dir.string(), "actor-9"), Error);
}

TEST_F(SecurityTest, MissingFilesAreOneLineErrorsNamingTheFile) {
  try {
    IdentityFiles({.enabled = true, .dir = Run().string()}, "actor-7");
    FAIL() << "no error for a missing identity";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("identities/actor-7/cert.pem' is missing"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  EXPECT_FALSE(IdentityFiles({.enabled = false}, "learner").has_value());
  EXPECT_THROW(IdentityFiles({.enabled = true, .dir = ""}, "learner"), Error);
}

}  // namespace
}  // namespace budvln::transport
