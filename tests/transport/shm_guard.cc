#include "shm_guard.h"

#include <filesystem>
#include <string_view>

#include "transport/shm_reaper.h"

namespace budvln::transport::testing {
namespace fs = std::filesystem;

namespace {

bool IsFastDdsShm(std::string_view name) {
  return name.starts_with("fastrtps_") || name.starts_with("fast_datasharing");
}

}  // namespace

std::set<std::string> ShmGuard::List() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    if (IsFastDdsShm(name)) names.insert(name);
  }
  return names;
}

std::set<std::string> ShmGuard::Unmapped(const std::set<std::string>& names) {
  const std::set<std::string> mapped = FilesMappedUnder("/dev/shm");
  std::set<std::string> out;
  for (const std::string& name : names) {
    if (mapped.count(name)) continue;
    // A lock file's segment may be mapped under its base name.
    std::string base = name;
    if (const size_t el = base.find("_el"); el != std::string::npos) base.resize(el);
    if (const size_t sl = base.find("_sl"); sl != std::string::npos) base.resize(sl);
    if (base != name && mapped.count(base)) continue;
    out.insert(name);
  }
  return out;
}

std::set<std::string> ShmGuard::MappedBy(int pid) {
  std::set<std::string> out;
  for (const std::string& name : FilesMappedBy(pid, "/dev/shm")) {
    if (IsFastDdsShm(name)) out.insert(name);
  }
  return out;
}

ShmGuard::ShmGuard() : before_(List()) {}

ShmGuard::~ShmGuard() {
  std::set<std::string> added;
  for (const std::string& name : List()) {
    if (!before_.count(name)) added.insert(name);
  }
  for (const std::string& name : Unmapped(added)) {
    std::error_code ec;
    fs::remove(fs::path("/dev/shm") / name, ec);
  }
}

}  // namespace budvln::transport::testing
