// Several processes on one DDS domain: 10,000 rollouts from 4 writers in 2
// processes reach a slower reader exactly once each, in order per writer.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "sample_records.h"
#include "shm_guard.h"
#include "transport/shm_reaper.h"
#include "transport/transport.h"

extern char** environ;

namespace budvln::transport {
namespace {

using std::chrono::milliseconds;

pid_t Spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(MultiProcess, TenThousandRolloutsFromFourWritersArriveExactlyOnce) {
  testing::ShmGuard shm;
  const int domain = testing::FreshDomainId();
  constexpr int kPerWriter = 2500, kWritersPerProcess = 2;
  TransportConfig config;
  config.domain_id = domain;
  config.profile = "loopback";
  auto learner = Transport::Create(config, "learner");
  auto reader = learner->MakeReader<Rollout>(testing::kTestRun);

  const std::string peer = BUDVLN_TRANSPORT_PEER;
  const std::string d = std::to_string(domain), w = std::to_string(kWritersPerProcess),
                    n = std::to_string(kPerWriter);
  const pid_t a = Spawn({peer, d, w, n, "0"});
  const pid_t b = Spawn({peer, d, w, n, std::to_string(2 * kPerWriter)});

  // The reader is slower than the writers: it pauses after every rollout.
  std::vector<int> seen(4 * kPerWriter, 0);
  std::vector<int64_t> last(4, -1);
  int received = 0, out_of_order = 0, foreign = 0;
  Rollout r;
  while (received < 4 * kPerWriter && reader->Take(&r, milliseconds(30000)) == ReadResult::kOk) {
    ++received;
    if (r.task_id >= seen.size()) {
      ++foreign;
      continue;
    }
    ++seen[r.task_id];
    const int writer = static_cast<int>(r.task_id / kPerWriter);
    out_of_order += static_cast<int64_t>(r.task_id) <= last[writer];
    last[writer] = static_cast<int64_t>(r.task_id);
    std::this_thread::sleep_for(std::chrono::microseconds(150));
  }
  std::fprintf(stderr, "received %d in total; last per writer %ld %ld %ld %ld\n", received,
               long(last[0]), long(last[1]), long(last[2]), long(last[3]));
  EXPECT_EQ(Wait(a), 0);
  EXPECT_EQ(Wait(b), 0);
  EXPECT_EQ(received, 4 * kPerWriter);
  EXPECT_EQ(foreign, 0);
  EXPECT_EQ(out_of_order, 0);
  int missing = 0, duplicated = 0;
  for (int c : seen) {
    missing += c == 0;
    duplicated += c > 1;
  }
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(duplicated, 0);
  EXPECT_EQ(reader->stats().total_rejected(), 0u);
  // Nothing more is in flight.
  EXPECT_EQ(reader->Take(&r, milliseconds(200)), ReadResult::kTimeout);
}

// transport.shared_memory: off, rollouts cross processes over UDP and
// neither process maps a Fast DDS shared-memory file; on (the default),
// data-sharing maps some (so the check can fail). Mappings, not /dev/shm
// listings: other tests may be making files at the same time.
TEST(MultiProcess, SharedMemoryOffCrossesProcessesWithoutSharedMemoryFiles) {
  testing::ShmGuard shm;
  for (const bool shared : {false, true}) {
    TransportConfig config;
    config.domain_id = testing::FreshDomainId();
    config.profile = "loopback";
    config.shared_memory = shared;
    auto learner = Transport::Create(config, "learner");
    auto reader = learner->MakeReader<Rollout>(testing::kTestRun);
    std::vector<std::string> args = {BUDVLN_TRANSPORT_PEER, std::to_string(config.domain_id), "1",
                                     "200", "0"};
    if (!shared) args.push_back("noshm");
    const pid_t peer = Spawn(args);
    int received = 0;
    Rollout r;
    std::set<std::string> added;
    while (received < 200 && reader->Take(&r, milliseconds(30000)) == ReadResult::kOk) {
      if (++received == 100) {  // both processes are at work
        added = testing::ShmGuard::MappedBy(getpid());
        for (const std::string& f : testing::ShmGuard::MappedBy(peer)) added.insert(f);
      }
    }
    EXPECT_EQ(Wait(peer), 0);
    EXPECT_EQ(received, 200) << "shared_memory " << shared;
    if (shared) {
      EXPECT_FALSE(added.empty()) << "data-sharing made no shared-memory file";
    } else {
      EXPECT_TRUE(added.empty()) << "shared_memory off, yet " << *added.begin() << " appeared";
    }
  }
}

// A peer killed with SIGKILL cannot remove its Fast DDS shared-memory files
// (its SHM segment and lock file, its writers' data-sharing pools); once no
// live process maps them, RemoveDeadFastDdsShm (which every dds transport
// runs when it opens and closes) removes every one of them.
TEST(MultiProcess, AKilledPeersSharedMemoryFilesAreRemoved) {
  testing::ShmGuard shm;
  TransportConfig config;
  config.domain_id = testing::FreshDomainId();
  config.profile = "loopback";
  config.clean_dead_shm = false;  // the explicit call below is what is tested
  std::set<std::string> theirs;
  {
    auto learner = Transport::Create(config, "learner");
    auto reader = learner->MakeReader<Rollout>(testing::kTestRun);
    const pid_t peer =
        Spawn({BUDVLN_TRANSPORT_PEER, std::to_string(config.domain_id), "1", "1000000", "0"});
    Rollout r;
    for (int received = 0; received < 50;) {
      ASSERT_EQ(reader->Take(&r, milliseconds(30000)), ReadResult::kOk);
      ++received;
    }
    for (const std::string& f : testing::ShmGuard::MappedBy(peer)) {
      if (!f.starts_with("fastrtps_port") && !f.starts_with("sem.")) theirs.insert(f);
    }
    // Our reader goes before the kill: a peer killed while it holds the
    // mutex of a reader's data-sharing notification makes Fast DDS end the
    // reader's process (docs/distributed.md, "Faults"), this test's.
    reader.reset();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ASSERT_EQ(::kill(peer, SIGKILL), 0);
    EXPECT_EQ(Wait(peer), -1);
  }  // the learner lets go of the peer's pools
  ASSERT_FALSE(theirs.empty()) << "the peer mapped no shared-memory file: nothing to check";
  // Lock files are not mapped: the peer's segments' ones are found by name.
  std::set<std::string> left;
  for (const std::string& f : testing::ShmGuard::List()) {
    if (theirs.count(f) != 0 || (f.ends_with("_el") && theirs.count(f.substr(0, f.size() - 3)))) {
      left.insert(f);
    }
  }
  ASSERT_FALSE(testing::ShmGuard::Unmapped(left).empty()) << "the kill left nothing to remove";
  // The grace a closing transport uses: other tests' processes starting now
  // keep their newest files.
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));
  RemoveDeadFastDdsShm("/dev/shm", std::chrono::seconds(3));
  for (const std::string& f : testing::ShmGuard::List()) {
    EXPECT_EQ(left.count(f), 0u) << "left behind: " << f;
  }
}

}  // namespace
}  // namespace budvln::transport
