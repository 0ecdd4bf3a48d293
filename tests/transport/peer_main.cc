// A helper process for multi-process transport tests: joins a DDS domain
// (loopback profile) and publishes rollouts from several writer threads.
//
//   budvln_transport_peer <domain> <writers> <per_writer> <first_task_id> [noshm] [run=HEX]
//
// noshm: transport.shared_memory off (UDP only, no data-sharing).
// run=HEX: the rollouts are of that run (32 hex digits), in its partition;
// default: testing::kTestRun.
// Writer w publishes task ids first + w * per_writer + i, i = 0..per_writer-1,
// in order, retrying every write that times out (back-pressure), after its
// reader has matched. Exits 0 when all are written, 1 on any failure.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "core/log.h"
#include "sample_records.h"
#include "transport/transport.h"

int main(int argc, char** argv) {
  using namespace budvln;
  using namespace budvln::transport;
  bool shared_memory = true, usage = argc < 5;
  RunId run = transport::testing::kTestRun;
  for (int i = 5; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "noshm") {
      shared_memory = false;
    } else if (arg.starts_with("run=") && RunId::Parse(arg.substr(4))) {
      run = *RunId::Parse(arg.substr(4));
    } else {
      usage = true;
    }
  }
  if (usage) {
    std::fprintf(stderr,
                 "usage: %s <domain> <writers> <per_writer> <first_task_id> [noshm] [run=HEX]\n",
                 argv[0]);
    return 2;
  }
  // spdlog's registry is made on the first log call; made here, before the
  // writer threads, rather than by two of them at once inside libspdlog,
  // whose (thread-safe) static initialisation ThreadSanitizer cannot see.
  InitLogging("info");
  TransportConfig config;
  config.domain_id = std::atoi(argv[1]);
  config.profile = "loopback";
  config.shared_memory = shared_memory;
  const int writers = std::atoi(argv[2]);
  const int per_writer = std::atoi(argv[3]);
  const uint64_t first = std::strtoull(argv[4], nullptr, 10);
  try {
    auto t = Transport::Create(config, "peer");
    std::vector<std::thread> threads;
    std::vector<int> failed(writers, 0);
    for (int w = 0; w < writers; ++w) {
      threads.emplace_back([&, w] {
        auto writer = t->MakeWriter<Rollout>(run);
        if (!writer->WaitForReaders(1, After(std::chrono::seconds(20)))) {
          failed[w] = 1;
          return;
        }
        Rng rng = Rng::Stream(first, "peer", w);
        Rollout r = transport::testing::MakeRollout(&rng, ObsKind::kFeatures, 1, 4, 0, 16);
        for (int i = 0; i < per_writer; ++i) {
          r.task_id = first + static_cast<uint64_t>(w) * per_writer + i;
          int attempts = 0;
          while (writer->Write(r, std::chrono::milliseconds(500)) != WriteResult::kOk) {
            if (++attempts > 120) {  // a minute without progress
              failed[w] = 1;
              return;
            }
          }
        }
        if (!writer->Flush(After(std::chrono::seconds(30)))) failed[w] = 1;
      });
    }
    for (auto& th : threads) th.join();
    for (int f : failed) {
      if (f) return 1;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "peer: %s\n", e.what());
    return 1;
  }
  return 0;
}
