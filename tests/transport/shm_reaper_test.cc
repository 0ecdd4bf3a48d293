// RemoveDeadFastDdsShm (transport/shm_reaper.h) on files laid out as Fast
// DDS lays them out, in a folder of the test's own: a group goes only when
// no live process maps it, its lock is free and it is older than the grace.
#include "transport/shm_reaper.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "testing.h"

namespace budvln::transport {
namespace {

namespace fs = std::filesystem;

void Make(const fs::path& p, size_t bytes, bool old = true) {
  std::ofstream(p, std::ios::binary) << std::string(bytes, 'x');
  if (old) fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::minutes(5));
}

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

TEST(ShmReaper, RemovesOnlyGroupsNoLiveProcessUses) {
  testing::TempDir dir;
  const fs::path d = dir.path();
  // Dead: a segment with its free lock, and a data-sharing pool no one maps.
  Make(d / "fastrtps_0123456789abcdef", 4096);
  Make(d / "fastrtps_0123456789abcdef_el", 0);
  Make(d / "fast_datasharing_01.0f.00.01_0.0.1.3", 8192);
  // Alive: a segment whose lock this process holds, a pool this process
  // maps, and a pool made a moment ago (within the grace).
  Make(d / "fastrtps_fedcba9876543210", 4096);
  Make(d / "fastrtps_fedcba9876543210_el", 0);
  const int lock = ::open((d / "fastrtps_fedcba9876543210_el").c_str(), O_RDONLY);
  ASSERT_GE(lock, 0);
  ASSERT_EQ(::flock(lock, LOCK_SH), 0);
  Make(d / "fast_datasharing_01.0f.00.02_0.0.1.3", 8192);
  const int fd = ::open((d / "fast_datasharing_01.0f.00.02_0.0.1.3").c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  void* map = ::mmap(nullptr, 8192, PROT_READ, MAP_SHARED, fd, 0);
  ASSERT_NE(map, MAP_FAILED);
  Make(d / "fast_datasharing_01.0f.00.03_0.0.1.3", 8192, /*old=*/false);
  // Never touched: ports (Fast DDS takes a dead port over itself) and
  // files that are not Fast DDS's.
  Make(d / "fastrtps_port7411", 1024);
  Make(d / "fastrtps_port7411_el", 0);
  Make(d / "sem.fastrtps_port7411_mutex", 32);
  Make(d / "other", 16);

  const ShmReaped r = RemoveDeadFastDdsShm(d.string());
  EXPECT_EQ(r.files, 3);
  EXPECT_EQ(r.bytes, 4096u + 8192u);
  EXPECT_EQ(Names(d), (std::set<std::string>{
                          "fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el",
                          "fast_datasharing_01.0f.00.02_0.0.1.3",
                          "fast_datasharing_01.0f.00.03_0.0.1.3", "fastrtps_port7411",
                          "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex", "other"}));
  // Once their users let go, they go too (the fresh pool with no grace).
  ::munmap(map, 8192);
  ::close(fd);
  ::close(lock);
  EXPECT_EQ(RemoveDeadFastDdsShm(d.string(), std::chrono::seconds(0)).files, 4);
  EXPECT_EQ(Names(d), (std::set<std::string>{"fastrtps_port7411", "fastrtps_port7411_el",
                                             "sem.fastrtps_port7411_mutex", "other"}));
  EXPECT_EQ(RemoveDeadFastDdsShm((d / "missing").string()).files, 0);
}

}  // namespace
}  // namespace budvln::transport
