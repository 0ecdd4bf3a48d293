#include "transport/link.h"

#include <thread>

namespace budvln::transport {

namespace {
constexpr auto kMatchPoll = std::chrono::milliseconds(5);
}

bool ByteWriter::WaitForReaders(int n, Deadline deadline) const {
  while (MatchedReaders() < n) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(kMatchPoll);
  }
  return true;
}

bool ByteReader::WaitForWriters(int n, Deadline deadline) const {
  while (MatchedWriters() < n) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(kMatchPoll);
  }
  return true;
}

}  // namespace budvln::transport
