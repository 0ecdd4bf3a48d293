// The learner and actors as separate processes over Fast DDS (loopback):
// the same run as with actor threads, bit for bit; actors killed with
// SIGKILL at random moments and replaced; the learner killed and resumed
// while its actors keep running.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "core/run_dir.h"
#include "run_fixture.h"
#include "shm_guard.h"
#include "testing.h"

namespace budvln {
namespace {

using testing::RunBudvln;
using testing::RunShell;
using Clock = std::chrono::steady_clock;

// A process started in the background through the shell; killed (SIGKILL)
// when the test lets go of it, so a failing test leaves nothing running.
struct Process {
  pid_t pid = 0;
  Process() = default;
  explicit Process(pid_t p) : pid(p) {}
  Process(Process&& o) noexcept : pid(std::exchange(o.pid, 0)) {}
  Process& operator=(Process&& o) noexcept {
    if (this != &o) {
      Reap();
      pid = std::exchange(o.pid, 0);
    }
    return *this;
  }
  ~Process() { Reap(); }
  void Reap() {
    if (pid > 0 && Alive()) {
      Kill();
      Wait(std::chrono::seconds(10));
    }
    pid = 0;
  }
  bool Alive() const {
    if (::kill(pid, 0) != 0) return false;
    const auto r = RunShell("ps -o stat= -p " + std::to_string(pid));
    return !r.out.empty() && r.out[0] != 'Z';
  }
  void Kill() const { ::kill(pid, SIGKILL); }
  // Waits until the process has exited; false at the timeout.
  bool Wait(std::chrono::seconds timeout) const {
    const auto deadline = Clock::now() + timeout;
    while (Alive()) {
      if (Clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return true;
  }
};

class DistributedTest : public RunTest {
 protected:
  // The run of every test here; `transport` picks the backend and domain.
  fs::path Config(const std::string& transport) {
    return WriteConfig("eval_splits: [val_unseen]",
                       transport +
                           "actors: {in_process: 2, envs: 3, heartbeat_seconds: 0.2}\n"
                           "pretrain: {updates: 10, instructions_per_update: 4}\n"
                           "learner: {updates: 8, instructions_per_update: 4, group_size: 3,\n"
                           "          checkpoint_every: 2, actor_timeout_seconds: 1.5,\n"
                           "          lease_seconds: 30}\n");
  }
  std::string Dds() const {
    // A domain per test and process, away from the transport tests' (1-200).
    static int counter = 0;
    return "transport: {backend: dds, profile: loopback, domain_id: " +
           std::to_string(201 + (::getpid() * 3 + counter++) % 30) + "}\n";
  }

  // The end of a process's log, for failure messages.
  std::string Tail(const std::string& log) const {
    const std::string text = ReadFile(runs_.path() / (log + ".err"));
    return text.size() > 3000 ? text.substr(text.size() - 3000) : text;
  }

  Process Start(const std::string& args, const std::string& log) {
    const std::string bin = (testing::BinaryDir() / "budvln").string();
    const fs::path out = runs_.path() / log;
    const auto r = RunShell(bin + " " + args + " >" + out.string() + ".out 2>" + out.string() +
                            ".err & echo $!");
    return Process(static_cast<pid_t>(std::stol(r.out)));
  }

  // The same run with actor threads over the in-memory transport.
  void Reference() {
    const auto r = RunBudvln("train --config " + Config("transport: {backend: memory}\n").string() +
                             " --set run.name=threads");
    ASSERT_EQ(r.code, 0) << r.err;
  }

  void ExpectSameAsReference(const std::string& name) {
    const fs::path a = runs_.path() / "threads", b = runs_.path() / name;
    for (const char* file : {"pretrained.ckpt", "finetuned.ckpt", "eval_budvln_val_unseen.jsonl"}) {
      EXPECT_TRUE(ReadFile(a / file) == ReadFile(b / file)) << file << " differs";
    }
    EXPECT_EQ(Timeless(Metrics("threads")), Timeless(Metrics(name)));
  }

  // Every evaluation episode once, and one accepted rollout per task.
  void ExpectEachTaskCountedOnce(const std::string& name) {
    const auto lines = ReadFile(runs_.path() / name / "eval_budvln_val_unseen.jsonl");
    std::set<int64_t> ids;
    int n = 0;
    std::istringstream in(lines);
    for (std::string line; std::getline(in, line); ++n) {
      ids.insert(nlohmann::json::parse(line)["episode_id"].get<int64_t>());
    }
    EXPECT_EQ(n, 12);
    EXPECT_EQ(ids.size(), 12u);
    uint64_t accepted = 0, expected = 0;
    for (const auto& j : Metrics(name)) {
      accepted += j["inbox"]["accepted"].get<uint64_t>();
      expected += j["phase"] == "eval" ? j["metrics"]["episodes"].get<uint64_t>() : 4;
    }
    EXPECT_EQ(accepted, expected);
  }
};

TEST_F(DistributedTest, ActorProcessesGiveTheActorThreadsResult) {
  Reference();
  const std::set<std::string> shm_before = transport::testing::ShmGuard::List();
  const fs::path config = Config(Dds());
  const std::string common =
      " --config " + config.string() + " --set run.name=processes --set run.log_level=info";
  Process learner = Start("learner" + common, "learner");
  Process a1 = Start("actor" + common, "actor1");
  Process a2 = Start("actor --envs 2" + common, "actor2");
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(600))) << Tail("learner");
  // The learner's stop command ends the actors.
  EXPECT_TRUE(a1.Wait(std::chrono::seconds(30))) << Tail("actor1");
  EXPECT_TRUE(a2.Wait(std::chrono::seconds(30))) << Tail("actor2");
  ASSERT_TRUE(fs::exists(runs_.path() / "processes" / "finetuned.ckpt"))
      << ReadFile(runs_.path() / "learner.err");
  ExpectSameAsReference("processes");
  ExpectEachTaskCountedOnce("processes");
  const std::string actor_log = ReadFile(runs_.path() / "actor1.err");
  EXPECT_NE(actor_log.find("joined learner"), std::string::npos) << actor_log;
  // Processes that ended cleanly leave no Fast DDS shared-memory files.
  for (const std::string& f : transport::testing::ShmGuard::List()) {
    EXPECT_TRUE(shm_before.count(f) != 0) << "left behind: " << f;
  }
}

TEST_F(DistributedTest, ActorsKilledAtRandomMomentsAndReplaced) {
  Reference();
  const fs::path config = Config(Dds());
  const std::string common =
      " --config " + config.string() + " --set run.name=faults --set run.log_level=info";
  Process learner = Start("learner" + common, "learner");
  std::vector<Process> actors;
  actors.push_back(Start("actor" + common, "actor0"));
  actors.push_back(Start("actor" + common, "actor1"));
  Rng rng = Rng::Stream(11, "actor kills", 0);
  int kills = 0;
  while (kills < 10 && learner.Alive()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300 + rng.UniformInt(2500)));
    if (!learner.Alive()) break;
    Process& victim = actors[rng.UniformInt(actors.size())];
    victim.Reap();
    ++kills;
    victim = Start("actor" + common, "actor" + std::to_string(actors.size() + kills));
  }
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(600))) << Tail("learner");
  for (const Process& a : actors) EXPECT_TRUE(a.Wait(std::chrono::seconds(30)));
  EXPECT_GE(kills, 5) << "the run ended before enough actors were killed";
  ASSERT_TRUE(fs::exists(runs_.path() / "faults" / "finetuned.ckpt"))
      << ReadFile(runs_.path() / "learner.err");
  ExpectSameAsReference("faults");
  ExpectEachTaskCountedOnce("faults");
}

// Regression: while the killed learner's reader was still matched, every
// timed-out rollout write burned a message id, and once `depth` ids were
// burned the credit window could never open again (the run stalled).
TEST_F(DistributedTest, LearnerKilledAndResumedWhileItsActorsKeepRunning) {
  Reference();
  const fs::path config = Config(Dds());
  const std::string common =
      " --config " + config.string() + " --set run.name=restart --set run.log_level=info";
  Process learner = Start("learner" + common, "learner0");
  Process a1 = Start("actor" + common, "actor1");
  Process a2 = Start("actor" + common, "actor2");
  const fs::path run = runs_.path() / "restart";
  const auto deadline = Clock::now() + std::chrono::minutes(5);
  while (Sequence(run) < 3 && learner.Alive() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(learner.Alive()) << "the run ended before the learner could be killed";
  learner.Kill();
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(10)));
  EXPECT_TRUE(a1.Alive() && a2.Alive()) << "actors must outlive their learner";
  learner = Start("learner --resume" + common, "learner1");
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(600))) << Tail("learner1");
  EXPECT_TRUE(a1.Wait(std::chrono::seconds(30))) << Tail("actor1");
  EXPECT_TRUE(a2.Wait(std::chrono::seconds(30))) << Tail("actor2");
  ASSERT_TRUE(fs::exists(run / "finetuned.ckpt")) << ReadFile(runs_.path() / "learner1.err");
  ExpectSameAsReference("restart");
  const std::string actor_log = ReadFile(runs_.path() / "actor1.err");
  EXPECT_NE(actor_log.find("the learner restarted"), std::string::npos) << actor_log;
}

TEST_F(DistributedTest, ABadPeerOnTheDomainIsCountedAndChangesNothing) {
  Reference();
  const std::string dds = Dds();
  const fs::path config = Config(dds);
  const std::string domain = dds.substr(dds.find("domain_id: ") + 11);
  const std::string common =
      " --config " + config.string() + " --set run.name=peer --set run.log_level=info";
  Process learner = Start("learner" + common, "learner");
  Process actor = Start("actor" + common, "actor1");
  // Rollouts of tasks nobody issued, many claiming future policy versions,
  // from two writers, while the run goes on.
  const auto r = RunShell(std::string(BUDVLN_TRANSPORT_PEER) + " " +
                          std::to_string(std::stoi(domain)) + " 2 150 1000000000");
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(600))) << Tail("learner");
  EXPECT_TRUE(actor.Wait(std::chrono::seconds(30))) << Tail("actor1");
  ExpectSameAsReference("peer");
  uint64_t rejected = 0, unknown = 0;
  for (const auto& j : Metrics("peer")) {
    if (j.contains("rejected_samples")) rejected = j["rejected_samples"].get<uint64_t>();
    unknown += j["inbox"]["unknown_task"].get<uint64_t>();
  }
  EXPECT_GT(rejected + unknown, 0u) << "the peer's samples were not counted";
}

TEST_F(DistributedTest, DiscoveryThroughAFastDdsDiscoveryServer) {
  if (RunShell("command -v fastdds").code != 0) GTEST_SKIP() << "fastdds (fastdds-tools) missing";
  const int port = 20000 + ::getpid() % 20000;
  const std::string server_address = "127.0.0.1:" + std::to_string(port);
  Process server(static_cast<pid_t>(std::stol(
      RunShell("fastdds discovery -i 0 -l 127.0.0.1 -p " + std::to_string(port) + " >" +
               (runs_.path() / "server.out").string() + " 2>&1 & echo $!")
          .out)));
  const std::string transport = "transport: {backend: dds, profile: loopback, domain_id: " +
                                std::to_string(201 + (::getpid() * 3 + 17) % 30) +
                                ", discovery_servers: [" + server_address + "]}\n";
  const std::string common = " --config " + Config(transport).string() +
                             " --set run.name=server --set run.log_level=info"
                             " --set pretrain.updates=2 --set learner.updates=2";
  Process learner = Start("learner" + common, "learner");
  Process actor = Start("actor" + common, "actor1");
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(300))) << Tail("learner");
  EXPECT_TRUE(actor.Wait(std::chrono::seconds(30))) << Tail("actor1");
  EXPECT_TRUE(fs::exists(runs_.path() / "server" / "finetuned.ckpt")) << Tail("learner");
  const std::string actor_log = ReadFile(runs_.path() / "actor1.err");
  EXPECT_NE(actor_log.find("joined learner"), std::string::npos) << actor_log;
}

}  // namespace
}  // namespace budvln
