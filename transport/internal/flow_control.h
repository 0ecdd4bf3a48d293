// Credit-based flow control of keep-all topics over Fast DDS.
//
// Why: in Fast DDS 2.9 a reliable keep-all reader whose history is full drops
// the samples that arrive meanwhile and never gets them again (the writer
// keeps them unacknowledged and blocks for good; measured with and without
// data-sharing, see docs/design.md). So the DDS reader history of keep-all
// topics is made large enough never to fill, and back-pressure comes from
// credits instead, with the semantics of topics.h: a writer may be at most
// `depth` messages ahead of what each reader has taken.
//
//   reader side (CreditSender)                  writer side (FlowGate)
//   Take() delivers message m of stream s  -->  credit topic "<topic>/flow"
//   consumed[s] = m; a credit sample lists      every reader's consumed[s];
//   (s, consumed[s]) for all streams; sent      Write of message m waits until
//   at once when a stream advanced by           m <= consumed + depth for every
//   depth/2; otherwise a thread sends it        live reader (one it has heard
//   within kRefresh; the thread also says       from within kStale)
//   hello to a new match (kMatchPoll) and
//   sends a keep-alive every kKeepAlive
//
// A reader the writer has heard from but that has taken nothing of its
// stream counts as having consumed up to the writer's position when it was
// first heard, or when the number of matched data readers last grew (its
// credit may come before its data reader matches). A writer waits (up to kHelloGrace) for a credit
// from every DDS-matched reader before it sends, so a new reader is never flooded.
//
// Thread safety: CreditSender is internally synchronized. FlowGate serves
// one writer: one WaitOpen at a time; Wake may be called from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "transport/internal/dds_adapter.h"
#include "transport/link.h"

namespace budvln::transport::internal {

inline constexpr auto kCreditRefresh = std::chrono::milliseconds(20);
inline constexpr auto kCreditKeepAlive = std::chrono::seconds(1);   // well under kCreditStale
inline constexpr auto kMatchPoll = std::chrono::milliseconds(100);  // hello to a new writer
inline constexpr auto kCreditStale = std::chrono::seconds(3);
inline constexpr auto kHelloGrace = std::chrono::seconds(3);

class CreditSender {
 public:
  // `partition`: that of the data reader it serves.
  CreditSender(std::shared_ptr<DdsParticipant> participant, const TopicSpec& spec,
               const std::string& partition);
  ~CreditSender();  // stops the refresh thread

  // The message `message_id` of `stream` was delivered to the caller.
  void Consumed(uint64_t stream, uint64_t message_id);

 private:
  void Send();          // requires mu_ held
  bool Unsent() const;  // a consumed id not yet sent; requires mu_ held
  void RefreshLoop();

  const int depth_;
  const uint64_t reader_id_;
  std::unique_ptr<DdsChunkWriter> writer_;
  std::mutex mu_;
  std::condition_variable refresh_cv_;      // stop, or a credit to send
  bool stop_ = false;                       // guarded by mu_
  std::map<uint64_t, uint64_t> consumed_;   // stream -> message id; guarded by mu_
  std::map<uint64_t, uint64_t> last_sent_;  // guarded by mu_
  std::vector<uint8_t> payload_;            // guarded by mu_
  std::thread refresher_;
};

class FlowGate {
 public:
  // `partition`: that of the data writer it gates.
  FlowGate(std::shared_ptr<DdsParticipant> participant, const TopicSpec& spec, uint64_t stream,
           const std::string& partition);

  enum class Wait { kOpen, kTimeout, kClosed };
  // Blocks until message `message_id` of this writer's stream may be sent
  // to the readers `data_writer` is matched with (asked again on every
  // wake-up, so a reader matching meanwhile counts), the deadline, or *closed.
  Wait WaitOpen(uint64_t message_id, const DdsChunkWriter& data_writer, Deadline deadline,
                const std::atomic<bool>& closed);
  // Wakes a WaitOpen (after Close()).
  void Wake();
  // The readers heard from within kCreditStale, after taking the credits
  // that arrived; the writer's thread only, like WaitOpen (tests use it to
  // wait for a reader's credit instead of racing discovery).
  int ReadersHeard();

 private:
  struct ReaderCredit {
    uint64_t base = 0;      // this writer's last message id when first heard
    uint64_t consumed = 0;  // valid when has_stream
    bool has_stream = false;
    Clock::time_point seen;
  };
  void Poll();                                  // requires mu_ held
  bool Open(uint64_t message_id, int matched);  // requires mu_ held

  const int depth_;
  const uint64_t stream_;
  // The on_data callback runs on a Fast DDS thread that holds the DDS
  // reader's lock: it may take only signal_mu_, and DDS calls are never made
  // with signal_mu_ held (lock order: DDS reader lock -> signal_mu_).
  std::mutex signal_mu_;
  std::condition_variable cv_;
  bool pending_ = false;  // guarded by signal_mu_
  // Used by the writer's thread only (one Write at a time):
  std::map<uint64_t, ReaderCredit> readers_;  // by reader id
  uint64_t last_requested_ = 0;
  int last_matched_ = 0;
  Clock::time_point matched_changed_;
  Clock::time_point last_report_{};  // debug log of a long wait
  ChunkHeader header_;
  std::vector<uint8_t> payload_;
  std::unique_ptr<DdsChunkReader> reader_;  // last: destroyed first
};

}  // namespace budvln::transport::internal
