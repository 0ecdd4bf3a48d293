#include "transport/link.h"

#include <fnmatch.h>

#include <thread>

namespace budvln::transport {

namespace {
constexpr auto kMatchPoll = std::chrono::milliseconds(5);
}  // namespace

bool PartitionsMatch(const std::string& a, const std::string& b) {
  // What Fast DDS does: either side may be the pattern.
  return a == b || fnmatch(a.c_str(), b.c_str(), FNM_NOESCAPE) == 0 ||
         fnmatch(b.c_str(), a.c_str(), FNM_NOESCAPE) == 0;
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
