// Transport benchmarks: rollout throughput and weight broadcast latency,
// between threads of one process and between processes, over the in-memory
// twin and Fast DDS (loopback profile, data-sharing), with memcpy bandwidth
// measured in the same run as the physical limit.
//
//   budvln_bench_transport [--benchmark_filter=...]
//
// Process-mode benchmarks re-run this binary as the peer process
// (--peer-rollouts / --peer-weights, see PeerMain).
#include <benchmark/benchmark.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "sample_records.h"
#include "transport/codec.h"
#include "transport/security.h"
#include "transport/transport.h"

extern char** environ;

namespace budvln::transport {
namespace {

using std::chrono::milliseconds;

std::string g_self;  // path of this binary, for spawning peers

enum Payload { kPixels60 = 0, kPixels22 = 1, kFeatures60 = 2 };
const char* PayloadName(int p) {
  return p == kPixels60 ? "pixels64x64x60" : p == kPixels22 ? "pixels64x64x22" : "features128x60";
}
Rollout MakePayload(int p, uint64_t seed) {
  Rng rng(seed);
  if (p == kFeatures60) return testing::MakeRollout(&rng, ObsKind::kFeatures, 1, 60, 0, 128);
  return testing::MakeRollout(&rng, ObsKind::kPixels, 1, p == kPixels60 ? 60 : 22);
}

TransportConfig Config(const std::string& backend, int domain) {
  TransportConfig c;
  c.backend = backend;
  c.domain_id = domain;
  c.profile = "loopback";
  return c;
}

int BenchDomain() {
  static std::atomic<int> n{0};
  return 201 + static_cast<int>((getpid() + n++) % 30);
}

pid_t Spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  return pid;
}

void Stop(pid_t pid) {
  kill(pid, SIGTERM);
  int status;
  waitpid(pid, &status, 0);
}

// --- memcpy: the limit every copy of a sample is measured against ---------

void BM_Memcpy(benchmark::State& state) {
  const size_t n = static_cast<size_t>(state.range(0));
  std::vector<uint8_t> a(n, 1), b(n);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), n);
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * n));
}
BENCHMARK(BM_Memcpy)->Arg(32 << 10)->Arg(256 << 10)->Arg(1 << 20)->Arg(10 << 20)->UseRealTime();

// Encode + decode alone (the codec's share of a transfer).
void BM_Codec(benchmark::State& state) {
  const Rollout r = MakePayload(static_cast<int>(state.range(0)), 1);
  std::vector<uint8_t> bytes;
  Rollout out;
  for (auto _ : state) {
    Encode(r, testing::kTestRun, &bytes);
    benchmark::DoNotOptimize(Decode(bytes, &out));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
  state.SetLabel(PayloadName(static_cast<int>(state.range(0))));
}

// --- rollouts: one writer (thread or process) to one reader ---------------

void WriteForever(Transport* t, int payload, const std::atomic<bool>* stop) {
  auto w = t->MakeWriter<Rollout>(testing::kTestRun);
  Rollout r = MakePayload(payload, 2);
  while (!stop->load()) {
    ++r.task_id;
    w->Write(r, milliseconds(100));  // kTimeout is back-pressure: try again
  }
}

// The timed loop of a rollout stream: 20 rollouts of warm-up (discovery,
// and the security handshake when on), then one Take per iteration. Returns
// the encoded size of a rollout.
size_t TakeRollouts(benchmark::State& state, Reader<Rollout>* reader) {
  Rollout r;
  for (int i = 0; i < 20; ++i) {
    if (reader->Take(&r, milliseconds(20000)) != ReadResult::kOk) {
      state.SkipWithError("no rollouts arrived");
      break;
    }
  }
  std::vector<uint8_t> bytes;
  Encode(r, testing::kTestRun, &bytes);
  for (auto _ : state) {
    if (reader->Take(&r, milliseconds(20000)) != ReadResult::kOk) {
      state.SkipWithError("stalled");
      break;
    }
  }
  return bytes.size();
}

// range(0): 0 memory / 1 dds; range(1): 0 thread / 1 process; range(2): payload
void BM_RolloutThroughput(benchmark::State& state) {
  const std::string backend = state.range(0) ? "dds" : "memory";
  const bool process = state.range(1) == 1;
  const int payload = static_cast<int>(state.range(2));
  const int domain = BenchDomain();
  auto learner = Transport::Create(Config(backend, domain), "bench-learner");
  auto reader = learner->MakeReader<Rollout>(testing::kTestRun);
  std::atomic<bool> stop{false};
  std::thread writer;
  std::unique_ptr<Transport> actor;
  pid_t peer = -1;
  if (process) {
    peer = Spawn({g_self, "--peer-rollouts", std::to_string(domain), std::to_string(payload)});
  } else {
    actor = Transport::Create(Config(backend, domain), "bench-actor");
    writer = std::thread(WriteForever, actor.get(), payload, &stop);
  }
  const size_t bytes = TakeRollouts(state, reader.get());
  stop = true;
  reader->Close();
  if (writer.joinable()) writer.join();
  if (peer > 0) Stop(peer);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["sample_KB"] = static_cast<double>(bytes) / 1024;
  state.SetLabel(backend + "/" + (process ? "process" : "thread") + "/" + PayloadName(payload));
}

// --- the cost of DDS Security: the same thread-to-thread rollout stream with
// and without authentication, access control and AES-GCM encryption ----------

// The run's security material, made once per process in a temp dir.
const std::string& SecurityDir() {
  static const std::string* dir = [] {
    auto* d = new std::string("/tmp/budvln_bench_security_" + std::to_string(getpid()));
    InitSecurity({.dir = *d, .actors = 1, .force = true});
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all("/tmp/budvln_bench_security_" + std::to_string(getpid()),
                                  ignored);
    });
    return d;
  }();
  return *dir;
}

// range(0): 0 plain / 1 secured; range(1): payload
void BM_SecuredRollouts(benchmark::State& state) {
  const bool secured = state.range(0) == 1;
  const int payload = static_cast<int>(state.range(1));
  const int domain = BenchDomain();
  TransportConfig lc = Config("dds", domain), ac = Config("dds", domain);
  if (secured) {
    lc.security = IdentityFiles({.enabled = true, .dir = SecurityDir()}, "learner");
    ac.security = IdentityFiles({.enabled = true, .dir = SecurityDir()}, "actor-1");
  }
  auto learner = Transport::Create(lc, "bench-learner");
  auto reader = learner->MakeReader<Rollout>(testing::kTestRun);
  auto actor = Transport::Create(ac, "bench-actor");
  std::atomic<bool> stop{false};
  std::thread writer(WriteForever, actor.get(), payload, &stop);
  const size_t bytes = TakeRollouts(state, reader.get());
  stop = true;
  reader->Close();
  writer.join();
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.SetLabel(std::string(secured ? "secured" : "plain") + "/" + PayloadName(payload));
}

// --- weights: one learner to N readers; latency until all have version v --

// range(0): readers; range(1): 0 thread / 1 process
void BM_WeightBroadcast(benchmark::State& state) {
  const int readers = static_cast<int>(state.range(0));
  const bool process = state.range(1) == 1;
  const int domain = BenchDomain();
  auto learner = Transport::Create(Config("dds", domain), "bench-learner");
  auto w = learner->MakeWriter<Weights>(testing::kTestRun);
  auto acks = learner->MakeReader<Task>(
      testing::kTestRun);  // process mode: peers ack with task_id = version
  std::atomic<uint64_t> got_total{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  std::vector<pid_t> peers;
  for (int i = 0; i < readers; ++i) {
    if (process) {
      peers.push_back(Spawn({g_self, "--peer-weights", std::to_string(domain)}));
    } else {
      threads.emplace_back([&] {
        auto t = Transport::Create(Config("dds", domain), "bench-actor");
        auto r = t->MakeReader<Weights>(testing::kTestRun);
        Weights got;
        while (!stop.load()) {
          if (r->Take(&got, milliseconds(50)) == ReadResult::kOk) got_total.fetch_add(1);
        }
      });
    }
  }
  if (!w->WaitForReaders(readers, After(milliseconds(20000)))) {
    state.SkipWithError("readers did not match");
  }
  std::this_thread::sleep_for(milliseconds(300));  // let the ack paths match too
  Rng rng(3);
  Weights weights = testing::MakeWeights(&rng, 2'621'440, 0);  // 10 MiB
  uint64_t version = 0;
  for (auto _ : state) {
    weights.version = ++version;
    const auto t0 = Clock::now();
    w->Write(weights, milliseconds(10000));
    bool ok = true;
    if (process) {
      int acked = 0;
      Task ack;
      while (acked < readers && (ok = acks->Take(&ack, milliseconds(10000)) == ReadResult::kOk)) {
        acked += ack.task_id == version;
      }
    } else {
      const uint64_t want = version * static_cast<uint64_t>(readers);
      while (got_total.load() < want && Clock::now() - t0 < milliseconds(10000)) {
        std::this_thread::yield();
      }
      ok = got_total.load() >= want;
    }
    if (!ok) {
      state.SkipWithError("a reader missed a version");
      break;
    }
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
    std::this_thread::sleep_for(milliseconds(20));  // updates are spaced in training
  }
  stop = true;
  for (auto& t : threads) t.join();
  for (pid_t p : peers) Stop(p);
  state.SetLabel(std::to_string(readers) + " readers/" + (process ? "process" : "thread") +
                 "/10MiB");
}

// --- peers -----------------------------------------------------------------

std::atomic<bool> g_stop{false};

int PeerMain(char** argv) {
  signal(SIGTERM, [](int) { g_stop = true; });
  const std::string mode = argv[1];
  const int domain = std::atoi(argv[2]);
  auto t = Transport::Create(Config("dds", domain), "bench-peer");
  if (mode == "--peer-rollouts") {
    WriteForever(t.get(), std::atoi(argv[3]), &g_stop);
    return 0;
  }
  auto r = t->MakeReader<Weights>(testing::kTestRun);
  auto ack = t->MakeWriter<Task>(testing::kTestRun);
  Weights got;
  while (!g_stop) {
    if (r->Take(&got, milliseconds(50)) != ReadResult::kOk) continue;
    Task a;
    a.task_id = got.version;
    ack->Write(a, milliseconds(1000));
  }
  return 0;
}

}  // namespace
}  // namespace budvln::transport

// Threads and processes, memory and DDS, three payloads.
BENCHMARK(budvln::transport::BM_Codec)->Arg(0)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(budvln::transport::BM_RolloutThroughput)
    ->ArgsProduct({{0}, {0}, {0, 1, 2}})
    ->ArgsProduct({{1}, {0, 1}, {0, 1, 2}})
    ->MinTime(1.0)
    ->UseRealTime();
BENCHMARK(budvln::transport::BM_SecuredRollouts)
    ->ArgsProduct({{0, 1}, {0, 2}})
    ->MinTime(1.0)
    ->UseRealTime();
BENCHMARK(budvln::transport::BM_WeightBroadcast)
    ->ArgsProduct({{1, 4, 8}, {0, 1}})
    ->Iterations(20)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  budvln::transport::g_self = argv[0];
  if (argc >= 3 && std::strncmp(argv[1], "--peer-", 7) == 0) {
    return budvln::transport::PeerMain(argv);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
