// Removes the Fast DDS shared-memory files (/dev/shm/fastrtps_*,
// /dev/shm/fast_datasharing_*) that appeared during a test and that no
// process still maps, so crashed or killed test processes leave nothing
// behind. Files that existed before, or that a live process maps (another
// test's), are left alone.
#pragma once

#include <set>
#include <string>

namespace budvln::transport::testing {

class ShmGuard {
 public:
  ShmGuard();
  ~ShmGuard();
  ShmGuard(const ShmGuard&) = delete;
  ShmGuard& operator=(const ShmGuard&) = delete;

  // Fast DDS shared-memory files present now.
  static std::set<std::string> List();

 private:
  std::set<std::string> before_;
};

}  // namespace budvln::transport::testing
