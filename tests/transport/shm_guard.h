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
  // Those of `names` that no live process maps (a lock file counts as mapped
  // when its segment is): left behind, unless a process is about to map
  // them. Other tests' live processes map theirs.
  static std::set<std::string> Unmapped(const std::set<std::string>& names);
  // The Fast DDS shared-memory files process `pid` maps now.
  static std::set<std::string> MappedBy(int pid);

 private:
  std::set<std::string> before_;
};

}  // namespace budvln::transport::testing
