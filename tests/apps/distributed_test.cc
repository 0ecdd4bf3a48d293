// The learner and actors as separate processes over Fast DDS (loopback):
// the same run as with actor threads, bit for bit; actors killed with
// SIGKILL at random moments and replaced; the learner killed and resumed
// while its actors keep running; runs that share a domain (in-process
// actors over DDS, and learner + actor processes) each ending exactly as
// alone; a run made anew in the same directory is another run.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "core/run_dir.h"
#include "run_fixture.h"
#include "sample_records.h"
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
  // A domain of this test's own, away from the transport tests' (1-200).
  static int Domain() { return testing::ReserveDomainId(201, 232); }
  // shared_memory false: UDP only, no data-sharing or SHM transport
  // (docs/distributed.md, "Faults": what a SIGKILL on one host can do).
  static std::string Dds(int domain = Domain(), bool shared_memory = true) {
    return "transport: {backend: dds, profile: loopback, domain_id: " + std::to_string(domain) +
           (shared_memory ? "" : ", shared_memory: false") + "}\n";
  }

  // The end of a process's log, for failure messages.
  // `ext` ".out": what went to standard output, where Fast DDS prints its
  // own errors.
  std::string Tail(const std::string& log, size_t chars = 3000,
                   const std::string& ext = ".err") const {
    const std::string text = ReadFile(runs_.path() / (log + ext));
    return text.size() > chars ? text.substr(text.size() - chars) : text;
  }

  // `prefix` runs before the binary (e.g. "ip netns exec NS", which execs it:
  // the pid is the binary's).
  Process Start(const std::string& args, const std::string& log, const std::string& prefix = "") {
    const std::string bin = (testing::BinaryDir() / "budvln").string();
    const fs::path out = runs_.path() / log;
    const auto r = RunShell(prefix + " " + bin + " " + args + " >" + out.string() + ".out 2>" +
                            out.string() + ".err & echo $!");
    return Process(static_cast<pid_t>(std::stol(r.out)));
  }

  // The command-line arguments of every process of run `name` over `transport`.
  std::string Args(const std::string& name, const std::string& transport) {
    return " --config " + Config(transport).string() + " --set run.name=" + name +
           " --set run.log_level=info";
  }

  // Waits for the learner to end the run (its stop command ends the actors)
  // and checks the run finished. Use under ASSERT_NO_FATAL_FAILURE.
  void WaitForTheRun(const Process& learner, const std::string& learner_log,
                     const std::vector<std::pair<const Process*, std::string>>& actors,
                     const std::string& name,
                     std::chrono::seconds timeout = std::chrono::seconds(600)) {
    if (!learner.Wait(timeout)) {
      // What each actor was doing says which side of the link stalled.
      std::string report;
      for (const auto& [actor, log] : actors) {
        report += "\n--- " + log + (actor->Alive() ? " (running)" : " (ended)") + ":\n" +
                  Tail(log, 1500) + Tail(log, 1000, ".out");
      }
      FAIL() << "the learner did not end in " << timeout.count() << " s:\n"
             << Tail(learner_log) << Tail(learner_log, 1000, ".out") << report;
    }
    for (const auto& [actor, log] : actors) {
      EXPECT_TRUE(actor->Wait(std::chrono::seconds(30))) << Tail(log);
    }
    ASSERT_TRUE(fs::exists(runs_.path() / name / "finetuned.ckpt")) << Tail(learner_log);
  }

  // The same run with actor threads over the in-memory transport, as run
  // `name` (`sets`: more --set options, e.g. another seed).
  void Reference(const std::string& name = "threads", const std::string& sets = "") {
    const auto r = RunBudvln("train --config " + Config("transport: {backend: memory}\n").string() +
                             " --set run.name=" + name + sets);
    ASSERT_EQ(r.code, 0) << r.err;
  }

  void ExpectSameAsReference(const std::string& name, const std::string& reference = "threads") {
    const fs::path a = runs_.path() / reference, b = runs_.path() / name;
    for (const char* file : {"pretrained.ckpt", "finetuned.ckpt", "eval_budvln_val_unseen.jsonl"}) {
      EXPECT_TRUE(ReadFile(a / file) == ReadFile(b / file)) << file << " of " << name << " differs";
    }
    EXPECT_EQ(Timeless(Metrics(reference)), Timeless(Metrics(name))) << name;
  }

  // The actor id an actor process logged at its start ("actor <16 hex> (pid").
  std::string ActorId(const std::string& log) const {
    const std::string text = ReadFile(runs_.path() / (log + ".err"));
    for (size_t p = text.find("actor "); p != std::string::npos; p = text.find("actor ", p + 1)) {
      if (text.compare(p + 22, 6, " (pid ") == 0) return text.substr(p + 6, 16);
    }
    ADD_FAILURE() << log << " logged no actor id";
    return "no actor id";
  }

  // Waits until metrics.jsonl has `target` lines (`lines()` counts them) or
  // the learner has ended, calling `sample` on the way. An actor that Fast
  // DDS ended meanwhile (it ends a process whose shared-memory mutex a killed
  // actor held: docs/distributed.md, "Faults"; its log, logs[i], says so) is
  // started again, as a supervisor would, and counted in *restarts; actors
  // that ended because the run did are left alone. Fails after 3 minutes
  // without reaching the target.
  void WaitForProgress(const Process& learner, std::vector<Process>* actors,
                       std::vector<std::string>* logs, const std::string& common,
                       const std::function<int()>& lines, int target, int* restarts,
                       const std::function<void()>& sample = {}) {
    const auto give_up = Clock::now() + std::chrono::minutes(3);
    for (int polls = 0; learner.Alive() && lines() < target; ++polls) {
      ASSERT_LT(Clock::now(), give_up) << "no progress for 3 minutes: " << lines() << " lines";
      if (sample) sample();
      if (polls % 50 == 0) {  // every half second: `ps` per process is not free
        for (size_t i = 0; i < actors->size(); ++i) {
          const bool ended_by_dds =
              !(*actors)[i].Alive() &&
              ReadFile(runs_.path() / ((*logs)[i] + ".err")).find("Interprocess mutex timeout") !=
                  std::string::npos;
          if (!ended_by_dds) continue;
          ++*restarts;
          (*logs)[i] = "actor-restarted" + std::to_string(*restarts);
          (*actors)[i] = Start("actor" + common, (*logs)[i]);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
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

// The Fast DDS shared-memory files that `pids` map, sampled every 50 ms
// while the object lives: what those processes created, whatever other
// tests on the host (which kill processes, leaving files until they clean
// up) do meanwhile.
class ShmSampler {
 public:
  explicit ShmSampler(std::vector<pid_t> pids)
      : pids_(std::move(pids)), thread_([this] {
          while (!stop_.load()) {
            std::vector<pid_t> pids;
            {
              std::lock_guard<std::mutex> lock(mu_);
              pids = pids_;
            }
            for (pid_t pid : pids) {
              const auto mapped = transport::testing::ShmGuard::MappedBy(pid);
              std::lock_guard<std::mutex> lock(mu_);
              seen_.insert(mapped.begin(), mapped.end());
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
          }
        }) {}
  ~ShmSampler() { Stop(); }
  // Samples `pid` too from now on (a process started later).
  void Add(pid_t pid) {
    std::lock_guard<std::mutex> lock(mu_);
    pids_.push_back(pid);
  }
  std::set<std::string> Stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    std::lock_guard<std::mutex> lock(mu_);
    return seen_;
  }

 private:
  std::mutex mu_;
  std::vector<pid_t> pids_;  // guarded by mu_
  std::set<std::string> seen_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Of the Fast DDS shared-memory files `ours` names, those still on the host
// that no live process maps (with their lock files): what a run left.
std::set<std::string> LeftBehind(const std::set<std::string>& ours) {
  std::set<std::string> present;
  for (const std::string& f : transport::testing::ShmGuard::List()) {
    const std::string base = f.ends_with("_el") ? f.substr(0, f.size() - 3) : f;
    if (!f.starts_with("fastrtps_port") && (ours.count(f) != 0 || ours.count(base) != 0)) {
      present.insert(f);
    }
  }
  return transport::testing::ShmGuard::Unmapped(present);
}

TEST_F(DistributedTest, ActorProcessesGiveTheActorThreadsResult) {
  Reference();
  const std::string common = Args("processes", Dds());
  Process learner = Start("learner" + common, "learner");
  Process a1 = Start("actor" + common, "actor1");
  Process a2 = Start("actor --envs 2" + common, "actor2");
  ShmSampler shm({learner.pid, a1.pid, a2.pid});
  ASSERT_NO_FATAL_FAILURE(
      WaitForTheRun(learner, "learner", {{&a1, "actor1"}, {&a2, "actor2"}}, "processes"));
  const std::set<std::string> ours = shm.Stop();
  ExpectSameAsReference("processes");
  ExpectEachTaskCountedOnce("processes");
  const std::string actor_log = ReadFile(runs_.path() / "actor1.err");
  EXPECT_NE(actor_log.find("joined learner"), std::string::npos) << actor_log;
  // Processes that ended cleanly leave none of the Fast DDS shared-memory
  // files they mapped (unless a live process, another test's, maps it too).
  // Only theirs count: another test's killed processes leave files until
  // that test cleans up (counting every file made this test fail on six
  // files of one participant while ActorsKilledAsTheRunProgressesAndReplaced
  // ran beside it).
  EXPECT_FALSE(ours.empty()) << "no shared-memory file seen: the check would be vacuous";
  for (const std::string& f : LeftBehind(ours)) ADD_FAILURE() << "left behind: /dev/shm/" << f;
}

TEST_F(DistributedTest, ActorsKilledAsTheRunProgressesAndReplaced) {
  Reference();
  const std::string common = Args("faults", Dds());
  std::string learner_log = "learner";
  Process learner = Start("learner" + common, learner_log);
  std::vector<Process> actors;
  std::vector<std::string> logs = {"actor0", "actor1"};
  for (const std::string& log : logs) actors.push_back(Start("actor" + common, log));
  // Fast DDS can end the learner when an actor killed on this host held one
  // of its shared-memory mutexes (docs/distributed.md, "Faults"). Then the
  // learner is resumed, as a user would, and the run must still end exactly
  // like the threaded one. Any other end of the learner fails below.
  const fs::path run = runs_.path() / "faults";
  int resumes = 0;
  const auto ended_by_fast_dds = [&] {
    return !learner.Alive() && !fs::exists(run / "finetuned.ckpt") &&
           ReadFile(runs_.path() / (learner_log + ".err")).find("Interprocess mutex timeout") !=
               std::string::npos;
  };
  const auto resume = [&] {
    std::printf(
        "Fast DDS ended the learner (a killed actor held its shared-memory mutex): "
        "resuming it\n");
    learner_log = "learner-resumed" + std::to_string(++resumes);
    learner = Start("learner" + common + " --resume", learner_log);
  };
  // Each kill waits for the run to progress, 1 or 2 more lines of
  // metrics.jsonl (an update or an evaluation) since the last kill, so the
  // run's 20 lines leave room for more kills than required however fast or
  // slow the host is.
  auto lines = [&] {
    std::ifstream in(run / "metrics.jsonl");
    int n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  Rng rng = Rng::Stream(11, "actor kills", 0);
  int kills = 0, at = 0, restarts = 0;
  while (kills < 10) {
    if (ended_by_fast_dds() && resumes < 3) resume();
    if (!learner.Alive()) break;
    const int target = at + 1 + static_cast<int>(rng.UniformInt(2));
    ASSERT_NO_FATAL_FAILURE(
        WaitForProgress(learner, &actors, &logs, common, lines, target, &restarts));
    if (!learner.Alive()) continue;
    at = lines();
    const size_t v = rng.UniformInt(actors.size());
    actors[v].Reap();
    ++kills;
    logs[v] = "actor" + std::to_string(actors.size() + kills);
    actors[v] = Start("actor" + common, logs[v]);
  }
  for (;;) {
    ASSERT_TRUE(learner.Wait(std::chrono::seconds(600))) << Tail(learner_log);
    if (!ended_by_fast_dds() || resumes >= 3) break;
    resume();
  }
  for (const Process& a : actors) EXPECT_TRUE(a.Wait(std::chrono::seconds(30)));
  EXPECT_GE(kills, 5) << "the run ended before enough actors were killed";
  std::printf("%d actors killed, %d that Fast DDS ended restarted, %d learner resumes\n", kills,
              restarts, resumes);
  ASSERT_TRUE(fs::exists(run / "finetuned.ckpt")) << Tail(learner_log);
  ExpectSameAsReference("faults");
  ExpectEachTaskCountedOnce("faults");
}

// Chaos: a distributed run (learner + 4 actor processes) under a seeded
// schedule of faults gated on the run's progress (lines of metrics.jsonl),
// not on time, so the schedule is the same on a fast or a loaded host: after
// every 1 or 2 new lines one actor is SIGKILLed and a new one started (10
// times), and at the 6th and 13th line the learner is SIGKILLed and started
// again with --resume (the actors keep running and rejoin it). The run must
// end exactly as the uninterrupted threaded one, every task counted once,
// with no process and no temporary file of the run left, and the learner's
// resident memory bounded.
TEST_F(DistributedTest, ChaosOfActorAndLearnerKillsEndsLikeTheUninterruptedRun) {
  Reference();
  const std::string common = Args("chaos", Dds());
  const fs::path run = runs_.path() / "chaos";
  std::string learner_log = "learner";
  Process learner = Start("learner" + common, learner_log);
  std::vector<Process> actors;
  std::vector<std::string> logs;
  for (int i = 0; i < 4; ++i) {
    logs.push_back("actor" + std::to_string(i));
    actors.push_back(Start("actor" + common, logs.back()));
  }
  std::vector<pid_t> started = {learner.pid};
  for (const Process& a : actors) started.push_back(a.pid);
  ShmSampler shm(started);  // every process's Fast DDS files, killed ones' too
  auto lines = [&] {
    std::ifstream in(run / "metrics.jsonl");
    int n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  auto rss_kb = [](pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
    }
    return 0L;
  };
  Rng rng = Rng::Stream(23, "chaos", 0);
  const std::vector<int> learner_kill_lines = {6, 13};
  int actor_kills = 0, learner_kills = 0, resumes = 0, at = 0, restarts = 0;
  std::vector<int64_t> rss;  // the learner's, sampled while it runs
  const auto deadline = Clock::now() + std::chrono::minutes(15);
  while (Clock::now() < deadline) {
    if (!learner.Alive()) {
      if (fs::exists(run / "finetuned.ckpt")) break;  // the run ended
      // Fast DDS may end a learner whose shared-memory mutex a killed actor
      // held (docs/distributed.md, "Faults"): resumed, as a user would.
      ASSERT_NE(ReadFile(runs_.path() / (learner_log + ".err")).find("Interprocess mutex timeout"),
                std::string::npos)
          << Tail(learner_log);
      ASSERT_LT(++resumes, 4) << "Fast DDS ended the learner again and again";
      learner_log = "learner-resumed-dds" + std::to_string(resumes);
      learner = Start("learner" + common + " --resume", learner_log);
      started.push_back(learner.pid);
      shm.Add(learner.pid);
      continue;
    }
    const int target = at + 1 + static_cast<int>(rng.UniformInt(2));
    ASSERT_NO_FATAL_FAILURE(WaitForProgress(learner, &actors, &logs, common, lines, target,
                                            &restarts,
                                            [&] { rss.push_back(rss_kb(learner.pid)); }));
    if (!learner.Alive()) continue;
    at = lines();
    if (learner_kills < 2 && at >= learner_kill_lines[learner_kills]) {
      learner.Reap();  // SIGKILL
      ++learner_kills;
      learner_log = "learner-resumed" + std::to_string(learner_kills);
      learner = Start("learner" + common + " --resume", learner_log);
      started.push_back(learner.pid);
      shm.Add(learner.pid);
      at = 0;  // the resumed run cuts metrics.jsonl back to its last commit
      continue;
    }
    if (actor_kills < 10) {
      const size_t v = rng.UniformInt(actors.size());
      actors[v].Reap();
      ++actor_kills;
      logs[v] = "actor-new" + std::to_string(actor_kills);
      actors[v] = Start("actor" + common, logs[v]);
      started.push_back(actors[v].pid);
      shm.Add(actors[v].pid);
    }
  }
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(60))) << Tail(learner_log);
  // Every actor ends after the learner's stop, except one the schedule
  // started so late that the run had stopped when it looked for it: such an
  // actor waits for a new run of that name, as it should (apps/cmd_actor.cc
  // FindRun: "its learner has stopped"), and is ended here.
  int late = 0;
  for (size_t i = 0; i < actors.size(); ++i) {
    if (actors[i].Wait(std::chrono::seconds(30))) continue;
    const std::string err = ReadFile(runs_.path() / (logs[i] + ".err"));
    const bool bound = err.find("actor: serving run") != std::string::npos;
    EXPECT_FALSE(bound) << "an actor of the run did not end after its stop: " << logs[i] << "\n"
                        << Tail(logs[i]);
    EXPECT_NE(err.find("its learner has stopped"), std::string::npos) << Tail(logs[i]);
    actors[i].Reap();
    ++late;
  }
  EXPECT_LE(late, 1) << "only the last actor started can arrive after the stop";
  std::printf(
      "%d actors and %d learners killed, %d actors that Fast DDS ended restarted, %d "
      "learners it ended resumed, %d actor arrived after the stop\n",
      actor_kills, learner_kills, restarts, resumes, late);
  EXPECT_EQ(actor_kills, 10) << "the run ended before the schedule's 10 actor kills";
  EXPECT_EQ(learner_kills, 2) << "the run ended before the schedule's 2 learner kills";
  ASSERT_TRUE(fs::exists(run / "finetuned.ckpt")) << Tail(learner_log);
  ExpectSameAsReference("chaos");
  ExpectEachTaskCountedOnce("chaos");
  // Nothing of the run is left: no process it started, no temporary file.
  for (pid_t pid : started) {
    const bool running = ::kill(pid, 0) == 0 &&
                         RunShell("ps -o stat= -p " + std::to_string(pid)).out.rfind("Z", 0) != 0;
    EXPECT_FALSE(running) << "process " << pid << " is still running";
  }
  for (const auto& e : fs::recursive_directory_iterator(run)) {
    EXPECT_NE(e.path().extension(), ".tmp") << "left behind: " << e.path();
  }
  // Nor the Fast DDS shared-memory files of the processes killed on the
  // way: the processes that ended cleanly removed them (transport.
  // clean_dead_shm), their own with them.
  const std::set<std::string> ours = shm.Stop();
  EXPECT_FALSE(ours.empty()) << "no shared-memory file seen: the check would be vacuous";
  for (const std::string& f : LeftBehind(ours)) ADD_FAILURE() << "left behind: /dev/shm/" << f;
  // The learner's memory does not grow with the faults: the largest resident
  // size of the run's second half is within 25% of the first half's.
  ASSERT_GT(rss.size(), 10u);
  const auto half = rss.begin() + static_cast<std::ptrdiff_t>(rss.size() / 2);
  const int64_t first = *std::max_element(rss.begin(), half),
                second = *std::max_element(half, rss.end());
  EXPECT_LE(second, first + first / 4)
      << "learner RSS " << first << " kB, then " << second << " kB";
}

// Regression: while the killed learner's reader was still matched, every
// timed-out rollout write burned a message id, and once `depth` ids were
// burned the credit window could never open again (the run stalled).
//
// Over UDP only: the learner is SIGKILLed next to actors that must keep
// running, and with shared memory a learner killed while it holds an
// actor's data-sharing mutex makes Fast DDS end that actor ("Interprocess
// mutex timeout"; docs/distributed.md, "Faults"), which no actor of this
// test may do. (The chaos test keeps shared memory and restarts such
// actors, as a supervisor would.) Seen once in CI, most likely this: the
// resumed learner heard from neither actor for 10 minutes (the test did not
// print the actors' logs yet).
TEST_F(DistributedTest, LearnerKilledAndResumedWhileItsActorsKeepRunning) {
  Reference();
  const std::string common = Args("restart", Dds(Domain(), /*shared_memory=*/false));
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
  ASSERT_NO_FATAL_FAILURE(
      WaitForTheRun(learner, "learner1", {{&a1, "actor1"}, {&a2, "actor2"}}, "restart"));
  ExpectSameAsReference("restart");
  const std::string actor_log = ReadFile(runs_.path() / "actor1.err");
  EXPECT_NE(actor_log.find("the learner restarted"), std::string::npos) << actor_log;
}

// Two runs at the same time on one domain and profile, with other seeds
// and lengths: first as two `budvln train` processes whose in-process actors
// use DDS (actors.external), then as two learners with an actor process
// each, bound by run name. Each ends exactly as it does alone; the shorter
// run's stop does not stop the longer one's actors; neither learner lists
// the other's actors. (Before run ids, the actors of one run served the
// other's learner and the second run to end failed with "no actor".)
TEST_F(DistributedTest, TwoRunsOnOneDomainAtOnceEachEndAsAlone) {
  const std::string shorter = " --set run.seed=6 --set learner.updates=4";
  Reference("solo_a");
  Reference("solo_b", shorter);
  const std::string dds = Dds();
  {
    const std::string external = " --set actors.external=true";
    Process a = Start("train" + Args("inproc_a", dds) + external, "inproc_a");
    std::this_thread::sleep_for(std::chrono::seconds(1));
    Process b = Start("train" + Args("inproc_b", dds) + external + shorter, "inproc_b");
    ASSERT_TRUE(b.Wait(std::chrono::seconds(600))) << Tail("inproc_b");
    ASSERT_TRUE(a.Wait(std::chrono::seconds(600))) << Tail("inproc_a");
  }
  ExpectSameAsReference("inproc_a", "solo_a");
  ExpectSameAsReference("inproc_b", "solo_b");

  const std::string a_args = Args("proc_a", dds) + " --set actors.join=proc_a";
  const std::string b_args = Args("proc_b", dds) + shorter + " --set actors.join=proc_b";
  // Actors first: each waits for the run it names while the other run's
  // learner is already announcing itself.
  Process actor_a = Start("actor" + a_args, "actor_a");
  Process actor_b = Start("actor" + b_args, "actor_b");
  Process learner_b = Start("learner" + b_args, "learner_b");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  Process learner_a = Start("learner" + a_args, "learner_a");
  ASSERT_NO_FATAL_FAILURE(WaitForTheRun(learner_b, "learner_b", {{&actor_b, "actor_b"}}, "proc_b"));
  // Run a's actor outlives run b, unless run a has ended too (on a loaded
  // machine it may): then its learner ends within seconds, which it could not
  // do had run b's stop taken its only actor away.
  if (!actor_a.Alive()) {
    EXPECT_TRUE(learner_a.Wait(std::chrono::seconds(30))) << "run b's end stopped run a's actor:\n"
                                                          << Tail("actor_a");
  }
  ASSERT_NO_FATAL_FAILURE(WaitForTheRun(learner_a, "learner_a", {{&actor_a, "actor_a"}}, "proc_a"));
  ExpectSameAsReference("proc_a", "solo_a");
  ExpectSameAsReference("proc_b", "solo_b");
  const std::string log_a = ReadFile(runs_.path() / "learner_a.err");
  const std::string log_b = ReadFile(runs_.path() / "learner_b.err");
  EXPECT_NE(log_a.find(ActorId("actor_a") + " joined"), std::string::npos) << log_a;
  EXPECT_EQ(log_a.find(ActorId("actor_b")), std::string::npos) << "run a listed b's actor";
  EXPECT_EQ(log_b.find(ActorId("actor_a")), std::string::npos) << "run b listed a's actor";
  const std::string actor_log = ReadFile(runs_.path() / "actor_a.err");
  EXPECT_NE(actor_log.find("ignoring run proc_b"), std::string::npos) << actor_log;
  EXPECT_EQ(actor_log.find("the learner restarted"), std::string::npos) << actor_log;
}

// A learner killed and started again with --overwrite in the same directory
// is a new run (a new id): the actor bound to the old run's id never serves
// it, while an actor joining by the run's name does, and the new run ends as
// a solo run.
TEST_F(DistributedTest, ARunMadeAnewInTheSameDirectoryIsAnotherRun) {
  Reference();
  const std::string common = Args("anew", Dds());
  const fs::path run = runs_.path() / "anew";
  Process learner = Start("learner" + common, "learner0");
  const auto deadline = Clock::now() + std::chrono::minutes(2);
  while (!fs::exists(run / "run_id") && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(fs::exists(run / "run_id")) << Tail("learner0");
  std::string old_id = ReadFile(run / "run_id");
  old_id.pop_back();  // the newline
  Process old_actor = Start("actor" + common + " --set actors.join=" + old_id, "old_actor");
  while (ReadFile(runs_.path() / "old_actor.err").find("joined learner") == std::string::npos &&
         Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(learner.Alive()) << "the run ended before the learner could be killed";
  learner.Kill();
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(10)));
  learner = Start("learner --overwrite" + common, "learner1");
  Process new_actor = Start("actor" + common + " --set actors.join=anew", "new_actor");
  ASSERT_NO_FATAL_FAILURE(WaitForTheRun(learner, "learner1", {{&new_actor, "new_actor"}}, "anew"));
  ExpectSameAsReference("anew");
  std::string new_id = ReadFile(run / "run_id");
  new_id.pop_back();
  EXPECT_NE(new_id, old_id);
  const std::string old_log = ReadFile(runs_.path() / "old_actor.err");
  EXPECT_NE(old_log.find("joined learner"), std::string::npos) << old_log;
  EXPECT_EQ(old_log.find("the learner restarted"), std::string::npos) << old_log;
  EXPECT_EQ(old_log.find("leaves after"), std::string::npos) << "the new run stopped the old actor";
  EXPECT_TRUE(old_actor.Alive());
  EXPECT_EQ(ReadFile(runs_.path() / "learner1.err").find(ActorId("old_actor")), std::string::npos)
      << "the new run listed the old run's actor";
}

// An actor waiting for a run that never appears gives up after
// actors.join_wait_seconds with one line naming the key and the run.
TEST_F(DistributedTest, AnActorWhoseRunNeverAppearsGivesUpWithOneLine) {
  const auto r = RunBudvln("actor" + Args("nobody", Dds()) +
                           " --set actors.join=nobody --set actors.join_wait_seconds=1");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("actors.join: no learner of run 'nobody' heard in 1 s"), std::string::npos)
      << r.err;
}

TEST_F(DistributedTest, ABadPeerOnTheDomainIsCountedAndChangesNothing) {
  Reference();
  const int domain = Domain();
  const std::string common = Args("peer", Dds(domain));
  Process learner = Start("learner" + common, "learner");
  Process actor = Start("actor" + common, "actor1");
  const fs::path id_file = runs_.path() / "peer" / "run_id";
  const auto deadline = Clock::now() + std::chrono::minutes(2);
  while (!fs::exists(id_file) && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::string run_id = ReadFile(id_file);
  run_id.pop_back();  // the newline
  // Rollouts of tasks nobody issued, many claiming future policy versions,
  // from two writers of the run, while the run goes on.
  const auto r = RunShell(std::string(BUDVLN_TRANSPORT_PEER) + " " + std::to_string(domain) +
                          " 2 150 1000000000 run=" + run_id);
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(learner.Wait(std::chrono::seconds(600))) << Tail("learner");
  EXPECT_TRUE(actor.Wait(std::chrono::seconds(30))) << Tail("actor1");
  ExpectSameAsReference("peer");
  // The peer's rollouts are well formed: those claiming a version the
  // learner never published are rejected as bad_policy_version (and for no
  // other reason), the others reach the inbox as unknown tasks.
  uint64_t future = 0, other = 0, unknown = 0;
  for (const auto& j : Metrics("peer")) {
    if (j.contains("rejected_samples")) {
      other = 0;
      for (const auto& [reason, n] : j["rejected_samples"].items()) {
        if (reason == "bad_policy_version") {
          future = n.get<uint64_t>();
        } else {
          other += n.get<uint64_t>();
        }
      }
    }
    unknown += j["inbox"]["unknown_task"].get<uint64_t>();
  }
  EXPECT_GT(future + unknown, 0u) << "the peer's samples were not counted";
  EXPECT_EQ(other, 0u) << "well-formed rollouts rejected for another reason than their version";
  // Each writer's rollouts all claim one policy version (the peer's
  // MakeRollout draw, recomputed here): one above every version the learner
  // ever published can only land in bad_policy_version, never in the inbox.
  uint64_t published = 0;
  for (const auto& j : Metrics("peer")) {
    if (j.contains("version")) published = std::max(published, j["version"].get<uint64_t>());
  }
  int future_writers = 0;
  for (int w = 0; w < 2; ++w) {
    Rng rng = Rng::Stream(1000000000, "peer", w);
    const Rollout sample = transport::testing::MakeRollout(&rng, ObsKind::kFeatures, 1, 4, 0, 16);
    future_writers += sample.policy_version > published ? 1 : 0;
  }
  ASSERT_GT(published, 0u);
  if (future_writers > 0) {
    EXPECT_GT(future, 0u) << future_writers << " writer(s) claimed a version above " << published;
  }
  EXPECT_LE(future, 150u * 2) << "more rejects than the peer sent";
}

TEST_F(DistributedTest, DiscoveryThroughAFastDdsDiscoveryServer) {
  // scripts/install-deps installs fastdds-tools: missing, it is a broken setup.
  ASSERT_EQ(RunShell("command -v fastdds").code, 0)
      << "fastdds (fastdds-tools) is missing: run scripts/install-deps";
  const int port = 20000 + ::getpid() % 20000;
  const std::string server_address = "127.0.0.1:" + std::to_string(port);
  Process server(static_cast<pid_t>(
      std::stol(RunShell("fastdds discovery -i 0 -l 127.0.0.1 -p " + std::to_string(port) + " >" +
                         (runs_.path() / "server.out").string() + " 2>&1 & echo $!")
                    .out)));
  const std::string transport =
      "transport: {backend: dds, profile: loopback, domain_id: " + std::to_string(Domain()) +
      ", discovery_servers: [" + server_address + "]}\n";
  const std::string common =
      Args("server", transport) + " --set pretrain.updates=2 --set learner.updates=2";
  Process learner = Start("learner" + common, "learner");
  Process actor = Start("actor" + common, "actor1");
  ASSERT_NO_FATAL_FAILURE(
      WaitForTheRun(learner, "learner", {{&actor, "actor1"}}, "server", std::chrono::seconds(300)));
  const std::string actor_log = ReadFile(runs_.path() / "actor1.err");
  EXPECT_NE(actor_log.find("joined learner"), std::string::npos) << actor_log;
}

TEST_F(DistributedTest, ASecuredRunGivesTheSameResult) {
  Reference();
  const fs::path pki = runs_.path() / "pki";
  const auto init = RunBudvln("security init " + pki.string() + " --actors 2");
  ASSERT_EQ(init.code, 0) << init.err;
  const std::string common =
      Args("secured", Dds()) + " --set security.enabled=true --set security.dir=" + pki.string();
  Process learner = Start("learner" + common, "learner");
  Process a1 = Start("actor" + common + " --set security.identity=actor-1", "actor1");
  Process a2 = Start("actor" + common + " --set security.identity=actor-2", "actor2");
  ASSERT_NO_FATAL_FAILURE(
      WaitForTheRun(learner, "learner", {{&a1, "actor1"}, {&a2, "actor2"}}, "secured"));
  ExpectSameAsReference("secured");
  // With security there is no open-domain warning.
  EXPECT_EQ(ReadFile(runs_.path() / "learner.err").find("is open"), std::string::npos);
}

// Two network namespaces joined by a veth pair stand for two hosts: the
// learner in one, two actors in the other, each namespace with loopback and
// its end of the veth only, unicast discovery through transport.initial_peers
// and UDP bound to the veth address. The run completes, and the learner's
// end of the veth received at least the bytes of the pixels its actors
// recorded for it (the pretraining demonstrations), so the rollouts crossed
// the veth.
class NetnsPair {
 public:
  NetnsPair() {
    const std::string id = std::to_string(::getpid() % 100000);
    a_ = "budvln_l" + id, b_ = "budvln_a" + id;
    const int net = ::getpid() % 200 + 20;
    ip_a_ = "10.213." + std::to_string(net) + ".1";
    ip_b_ = "10.213." + std::to_string(net) + ".2";
    dev_a_ = "bvl" + id, dev_b_ = "bva" + id;
    const std::string script =
        "set -e; ip netns add " + a_ + "; ip netns add " + b_ + "; ip link add " + dev_a_ +
        " type veth peer name " + dev_b_ + "; ip link set " + dev_a_ + " netns " + a_ +
        "; ip link set " + dev_b_ + " netns " + b_ + "; ip -n " + a_ + " addr add " + ip_a_ +
        "/24 dev " + dev_a_ + "; ip -n " + b_ + " addr add " + ip_b_ + "/24 dev " + dev_b_ +
        "; for ns in " + a_ + " " + b_ + "; do ip -n $ns link set lo up; done; ip -n " + a_ +
        " link set " + dev_a_ + " up; ip -n " + b_ + " link set " + dev_b_ + " up";
    const auto r = RunShell(script + " 2>&1");
    error_ = r.code == 0 ? "" : r.out;
  }
  ~NetnsPair() {
    RunShell("ip netns del " + a_ + " 2>/dev/null; ip netns del " + b_ + " 2>/dev/null");
  }
  // Empty when the namespaces are up; else why not (e.g. not root).
  const std::string& error() const { return error_; }
  std::string ExecA() const { return "ip netns exec " + a_; }
  std::string ExecB() const { return "ip netns exec " + b_; }
  const std::string& ip_a() const { return ip_a_; }
  const std::string& ip_b() const { return ip_b_; }
  uint64_t ReceivedBytesA() const {
    const auto r = RunShell("ip -n " + a_ + " -s -j link show " + dev_a_);
    return nlohmann::json::parse(r.out)[0]["stats64"]["rx"]["bytes"].get<uint64_t>();
  }

 private:
  std::string a_, b_, ip_a_, ip_b_, dev_a_, dev_b_, error_;
};

TEST_F(DistributedTest, LearnerAndActorsOnTwoHostsJoinedByAVeth) {
  // Only an explicit opt-out skips it (scripts/test says so in its last
  // line); anywhere else, a host that cannot make the namespaces fails it.
  if (std::getenv("BUDVLN_SKIP_NETNS") != nullptr) {
    GTEST_SKIP() << "BUDVLN_SKIP_NETNS is set: the two-host test did not run";
  }
  ASSERT_EQ(::geteuid(), 0u) << "network namespaces need root (CAP_NET_ADMIN); set "
                                "BUDVLN_SKIP_NETNS=1 to skip this test knowingly";
  NetnsPair net;
  ASSERT_TRUE(net.error().empty()) << "cannot create network namespaces: " << net.error();
  const std::string transport =
      "transport: {backend: dds, profile: default, domain_id: " + std::to_string(Domain()) + "}\n";
  const std::string common = Args("hosts", transport);
  const std::string learner_net = " --set transport.interfaces=[" + net.ip_a() +
                                  "] --set transport.initial_peers=[" + net.ip_b() + "]";
  const std::string actor_net = " --set transport.interfaces=[" + net.ip_b() +
                                "] --set transport.initial_peers=[" + net.ip_a() + "]";
  const uint64_t before = net.ReceivedBytesA();
  Process learner = Start("learner" + common + learner_net, "learner", net.ExecA());
  Process a1 = Start("actor" + common + actor_net, "actor1", net.ExecB());
  Process a2 = Start("actor" + common + actor_net, "actor2", net.ExecB());
  ASSERT_NO_FATAL_FAILURE(
      WaitForTheRun(learner, "learner", {{&a1, "actor1"}, {&a2, "actor2"}}, "hosts"));
  ExpectEachTaskCountedOnce("hosts");
  const uint64_t received = net.ReceivedBytesA() - before;
  // Pretraining ships pixels (64 x 64 x 3 bytes per step) of every step.
  uint64_t pretrain_steps = 0;
  for (const auto& j : Metrics("hosts")) {
    if (j["phase"] == "pretrain") pretrain_steps = j["env_steps"].get<uint64_t>();
  }
  ASSERT_GT(pretrain_steps, 0u);
  std::printf("learner's veth received %llu bytes; %llu pixel steps of pretraining\n",
              static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(pretrain_steps));
  EXPECT_GE(received, pretrain_steps * 64 * 64 * 3)
      << "the learner's veth received " << received << " bytes for " << pretrain_steps
      << " pixel steps: the rollouts did not cross it";
  const std::string actor_log = ReadFile(runs_.path() / "actor1.err");
  EXPECT_NE(actor_log.find("joined learner"), std::string::npos) << actor_log;
  // Bound to a non-loopback interface without security: each process warns once.
  const std::string learner_log = ReadFile(runs_.path() / "learner.err");
  EXPECT_NE(learner_log.find("DDS domain"), std::string::npos) << learner_log;
  EXPECT_NE(learner_log.find("is open"), std::string::npos) << learner_log;
}

}  // namespace
}  // namespace budvln
