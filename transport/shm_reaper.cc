#include "transport/shm_reaper.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string_view>
#include <vector>

namespace budvln::transport {
namespace {

namespace fs = std::filesystem;

// A segment's files: the segment and its lock file (`_el`, `_sl`).
// Ports (`fastrtps_port<N>`, shared by every participant on that port
// number) are left to Fast DDS, which takes over a dead port itself.
bool Candidate(std::string_view name) {
  if (name.starts_with("fast_datasharing_")) return true;
  return name.starts_with("fastrtps_") && !name.starts_with("fastrtps_port");
}

std::string GroupOf(std::string name) {
  if (name.ends_with("_el") || name.ends_with("_sl")) name.resize(name.size() - 3);
  return name;
}

// Whether no live process holds `lock` locked (a lock we cannot open or
// test counts as held).
bool LockIsFree(const fs::path& lock) {
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);  // releases the lock just taken
  return free;
}

// Adds to *mapped the names of the files under `dir` that the process of
// /proc entry `proc` maps (none when it has ended).
void AddMappedBy(const fs::path& proc, const std::string& dir, std::set<std::string>* mapped) {
  const std::string prefix = dir + "/";
  std::ifstream maps(proc / "maps");
  for (std::string line; std::getline(maps, line);) {
    const size_t at = line.find(prefix);
    if (at == std::string::npos) continue;
    std::string name = line.substr(at + prefix.size());
    if (name.ends_with(" (deleted)")) name.resize(name.size() - 10);
    mapped->insert(name);
  }
}

}  // namespace

std::set<std::string> FilesMappedUnder(const std::string& dir) {
  std::set<std::string> mapped;
  std::error_code ec;
  for (const auto& proc : fs::directory_iterator("/proc", ec))
    AddMappedBy(proc.path(), dir, &mapped);
  return mapped;
}

std::set<std::string> FilesMappedBy(int pid, const std::string& dir) {
  std::set<std::string> mapped;
  AddMappedBy(fs::path("/proc") / std::to_string(pid), dir, &mapped);
  return mapped;
}

ShmReaped RemoveDeadFastDdsShm(const std::string& dir, std::chrono::seconds grace) {
  ShmReaped out;
  std::map<std::string, std::vector<fs::path>> groups;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (Candidate(name)) groups[GroupOf(name)].push_back(e.path());
  }
  if (groups.empty()) return out;
  const std::set<std::string> mapped = FilesMappedUnder(dir);
  const auto recent = fs::file_time_type::clock::now() - grace;
  for (const auto& [group, files] : groups) {
    bool alive = false;
    for (const fs::path& f : files) {
      const std::string name = f.filename().string();
      std::error_code e1;
      const auto written = fs::last_write_time(f, e1);
      if (mapped.count(name) != 0 || e1 || written > recent || (name != group && !LockIsFree(f))) {
        alive = true;
        break;
      }
    }
    if (alive) continue;
    for (const fs::path& f : files) {
      std::error_code e1, e2;
      const uintmax_t size = fs::file_size(f, e1);
      if (fs::remove(f, e2) && !e2) {
        ++out.files;
        if (!e1) out.bytes += size;
      }
    }
  }
  return out;
}

}  // namespace budvln::transport
