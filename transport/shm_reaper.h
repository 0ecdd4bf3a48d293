// Fast DDS's shared-memory files left by processes that ended without
// closing them (SIGKILL, the OOM killer, a node's preemption), found and
// removed.
//
// Fast DDS keeps, in /dev/shm, its SHM transport's segments
// (`fastrtps_<16 hex>`) and ports (`fastrtps_port<N>`, with the semaphore
// `sem.fastrtps_port<N>_mutex`), each with a lock file (`_el` or `_sl`) its
// live users hold locked, and data-sharing pools (`fast_datasharing_<guid>`)
// that their writer and readers keep mapped. A process that ends normally
// removes its own; one that is killed cannot, and every such process leaves
// megabytes behind (its writers' pools), which add up on a host whose
// actors are killed again and again. A group of files (a segment or port
// with its lock file and semaphore) is removed when:
//   - no live process maps any of its files (/proc/<pid>/maps),
//   - its lock file, if it has one, can be locked (no live user holds it),
//   - and none of its files changed in the last `grace` (a file being made
//     is not mapped yet).
// That is the rule of Fast DDS's own `fastdds shm clean`, extended to the
// data-sharing pools, which that tool does not look at. Files of other
// users that this process may not remove are left, silently.
//
// Thread safety: reentrant; concurrent calls (several processes starting at
// once) may race to remove the same file, which is harmless.
#pragma once

#include <chrono>
#include <cstdint>
#include <set>
#include <string>

namespace budvln::transport {

struct ShmReaped {
  int files = 0;       // files removed
  uint64_t bytes = 0;  // their sizes
};

// The names of the files directly under `dir` that some live process maps
// now (from every /proc/<pid>/maps).
std::set<std::string> FilesMappedUnder(const std::string& dir);
// The same for one process (empty when it has ended).
std::set<std::string> FilesMappedBy(int pid, const std::string& dir);

ShmReaped RemoveDeadFastDdsShm(const std::string& dir = "/dev/shm",
                               std::chrono::seconds grace = std::chrono::seconds(10));

}  // namespace budvln::transport
