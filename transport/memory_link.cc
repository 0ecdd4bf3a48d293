#include "transport/memory_link.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>

#include "core/error.h"
#include "transport/internal/wait.h"

namespace budvln::transport {
namespace {

using Message = std::shared_ptr<const std::vector<uint8_t>>;

struct WriterState;

struct ReaderQueue {
  std::string partition;                                        // immutable
  std::deque<std::pair<const WriterState*, Message>> messages;  // guarded by Channel::mu
  std::map<const WriterState*, size_t> per_writer;  // queued messages; guarded by Channel::mu
  bool closed = false;                              // guarded by Channel::mu
};

struct WriterState {
  std::string partition;        // immutable
  std::deque<Message> history;  // transient-local: newest `depth`; guarded by Channel::mu
  bool closed = false;          // guarded by Channel::mu
};

// One topic of one domain.
struct Channel {
  explicit Channel(const TopicSpec& s) : spec(s) {}
  const TopicSpec& spec;
  std::mutex mu;
  std::condition_variable changed;  // any queue grew or shrank, or something closed
  std::set<ReaderQueue*> readers;
  std::set<WriterState*> writers;
};

struct Domain {
  std::array<std::unique_ptr<Channel>, kNumTopics> channels;
  Domain() {
    for (int t = 0; t < kNumTopics; ++t) {
      channels[t] = std::make_unique<Channel>(Spec(static_cast<Topic>(t)));
    }
  }
};

// Process-wide registry of live domains.
std::shared_ptr<Domain> AttachDomain(int domain_id) {
  static std::mutex mu;
  static std::map<int, std::weak_ptr<Domain>> domains;
  std::lock_guard<std::mutex> lock(mu);
  std::shared_ptr<Domain> d = domains[domain_id].lock();
  if (!d) {
    d = std::make_shared<Domain>();
    domains[domain_id] = d;
  }
  return d;
}

// Whether a writer and a reader of one channel meet (their partitions match).
bool Meet(const WriterState& w, const ReaderQueue& r) {
  return PartitionsMatch(w.partition, r.partition);
}

void PopFront(ReaderQueue* r) {
  const auto it = r->per_writer.find(r->messages.front().first);
  if (it != r->per_writer.end() && --it->second == 0) r->per_writer.erase(it);
  r->messages.pop_front();
}

class MemoryWriter final : public ByteWriter {
 public:
  MemoryWriter(std::shared_ptr<Domain> domain, Topic topic, const std::string& partition)
      : domain_(std::move(domain)), ch_(*domain_->channels[static_cast<int>(topic)]) {
    state_.partition = partition;
    std::lock_guard<std::mutex> lock(ch_.mu);
    ch_.writers.insert(&state_);
    ch_.changed.notify_all();
  }
  ~MemoryWriter() override {
    std::lock_guard<std::mutex> lock(ch_.mu);
    ch_.writers.erase(&state_);
    for (ReaderQueue* r : ch_.readers) {  // its queued messages stay, unattributed
      r->per_writer.erase(&state_);
      for (auto& [w, m] : r->messages) {
        if (w == &state_) w = nullptr;
      }
    }
    ch_.changed.notify_all();
  }

  WriteResult Write(std::span<const uint8_t> message, Deadline deadline) override {
    if (message.size() > ch_.spec.max_message_bytes) return WriteResult::kTooLarge;
    auto msg = std::make_shared<const std::vector<uint8_t>>(message.begin(), message.end());
    std::unique_lock<std::mutex> lock(ch_.mu);
    const size_t depth = static_cast<size_t>(ch_.spec.depth);
    if (ch_.spec.keep_all) {
      // A writer may be `depth` messages ahead of each reader (topics.h).
      const auto room = [&] {
        if (state_.closed) return true;
        for (const ReaderQueue* r : ch_.readers) {
          if (!Meet(state_, *r)) continue;
          const auto it = r->per_writer.find(&state_);
          if (!r->closed && it != r->per_writer.end() && it->second >= depth) return false;
        }
        return true;
      };
      if (!internal::WaitUntil(ch_.changed, lock, deadline, room)) return WriteResult::kTimeout;
    }
    if (state_.closed) return WriteResult::kClosed;
    for (ReaderQueue* r : ch_.readers) {
      if (r->closed || !Meet(state_, *r)) continue;
      r->messages.emplace_back(&state_, msg);
      ++r->per_writer[&state_];
      if (!ch_.spec.keep_all && r->messages.size() > depth) PopFront(r);
    }
    if (ch_.spec.transient_local) {
      state_.history.push_back(msg);
      if (state_.history.size() > depth) state_.history.pop_front();
    }
    ch_.changed.notify_all();
    return WriteResult::kOk;
  }

  // Messages are in the readers' queues as soon as Write returns.
  bool Flush(Deadline) override { return true; }

  int MatchedReaders() const override {
    std::lock_guard<std::mutex> lock(ch_.mu);
    return static_cast<int>(std::count_if(ch_.readers.begin(), ch_.readers.end(),
                                          [&](const ReaderQueue* r) { return Meet(state_, *r); }));
  }

  void Close() override {
    std::lock_guard<std::mutex> lock(ch_.mu);
    state_.closed = true;
    ch_.changed.notify_all();
  }

 private:
  std::shared_ptr<Domain> domain_;
  Channel& ch_;
  WriterState state_;
};

class MemoryReader final : public ByteReader {
 public:
  MemoryReader(std::shared_ptr<Domain> domain, Topic topic, const std::string& partition)
      : domain_(std::move(domain)), ch_(*domain_->channels[static_cast<int>(topic)]) {
    queue_.partition = partition;
    std::lock_guard<std::mutex> lock(ch_.mu);
    if (ch_.spec.transient_local) {
      for (const WriterState* w : ch_.writers) {
        if (!Meet(*w, queue_)) continue;
        for (const Message& m : w->history) {
          queue_.messages.emplace_back(w, m);
          ++queue_.per_writer[w];
        }
      }
    }
    ch_.readers.insert(&queue_);
    ch_.changed.notify_all();
  }
  ~MemoryReader() override {
    std::lock_guard<std::mutex> lock(ch_.mu);
    ch_.readers.erase(&queue_);
    ch_.changed.notify_all();  // a writer blocked on this queue may go on
  }

  ReadResult Take(std::vector<uint8_t>* out, Deadline deadline) override {
    std::unique_lock<std::mutex> lock(ch_.mu);
    if (!internal::WaitUntil(ch_.changed, lock, deadline,
                             [&] { return queue_.closed || !queue_.messages.empty(); })) {
      return ReadResult::kTimeout;
    }
    if (queue_.closed) return ReadResult::kClosed;
    Message m = queue_.messages.front().second;
    PopFront(&queue_);
    ch_.changed.notify_all();  // room for a blocked writer
    lock.unlock();
    out->assign(m->begin(), m->end());
    return ReadResult::kOk;
  }

  int MatchedWriters() const override {
    std::lock_guard<std::mutex> lock(ch_.mu);
    return static_cast<int>(std::count_if(ch_.writers.begin(), ch_.writers.end(),
                                          [&](const WriterState* w) { return Meet(*w, queue_); }));
  }
  uint64_t incomplete() const override { return 0; }

  void Close() override {
    std::lock_guard<std::mutex> lock(ch_.mu);
    queue_.closed = true;
    ch_.changed.notify_all();
  }

 private:
  std::shared_ptr<Domain> domain_;
  Channel& ch_;
  ReaderQueue queue_;
};

class MemoryLink final : public Link {
 public:
  explicit MemoryLink(int domain_id) : domain_(AttachDomain(domain_id)) {}
  std::unique_ptr<ByteWriter> OpenWriter(Topic topic, const std::string& partition) override {
    BUDVLN_CHECK(!partition.empty());
    return std::make_unique<MemoryWriter>(domain_, topic, partition);
  }
  std::unique_ptr<ByteReader> OpenReader(Topic topic, const std::string& partition) override {
    BUDVLN_CHECK(!partition.empty());
    return std::make_unique<MemoryReader>(domain_, topic, partition);
  }
  std::string_view backend() const override { return "memory"; }

 private:
  std::shared_ptr<Domain> domain_;
};

}  // namespace

std::unique_ptr<Link> MakeMemoryLink(int domain_id) {
  return std::make_unique<MemoryLink>(domain_id);
}

}  // namespace budvln::transport
