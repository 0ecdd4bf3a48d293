#include "testing.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace budvln::testing {

namespace fs = std::filesystem;

fs::path SourceDir() { return BUDVLN_TEST_SOURCE_DIR; }

fs::path BinaryDir() { return BUDVLN_TEST_BINARY_DIR; }

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = fs::temp_directory_path() /
          ("budvln_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  // BUDVLN_KEEP_TEST_DIRS=1 keeps them, to look at what a failed test wrote.
  const char* keep = std::getenv("BUDVLN_KEEP_TEST_DIRS");
  if (keep != nullptr && std::string(keep) == "1") return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

CommandResult RunShell(const std::string& command) {
  TempDir tmp;
  const fs::path err_file = tmp / "stderr";
  const std::string cmd = command + " 2>" + err_file.string();
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  r.err.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

CommandResult RunBudvln(const std::string& args) {
  return RunShell((BinaryDir() / "budvln").string() + " " + args);
}

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

void WriteText(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

int ReserveDomainId(int lo, int hi) {
  const fs::path dir = fs::temp_directory_path() / "budvln-test-domains";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const int n = hi - lo + 1;
  const int start = static_cast<int>(static_cast<unsigned>(::getpid()) % static_cast<unsigned>(n));
  for (int k = 0; k < n; ++k) {
    const int id = lo + (start + k) % n;
    const fs::path file = dir / (std::to_string(id) + ".lock");
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    // Held (the descriptor stays open) until the process exits.
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return id;
    ::close(fd);
  }
  std::fprintf(stderr, "ReserveDomainId: every DDS domain in [%d, %d] is held (%s)\n", lo, hi,
               dir.c_str());
  std::abort();
}

}  // namespace budvln::testing
