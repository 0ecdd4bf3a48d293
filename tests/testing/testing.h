// Helpers shared by the test suites: temporary directories, running the
// `budvln` binary, paths of the source and build trees.
#pragma once

#include <filesystem>
#include <string>

namespace budvln::testing {

// The source tree and the build tree the tests were built from.
std::filesystem::path SourceDir();
std::filesystem::path BinaryDir();

// A fresh directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int code = -1;    // exit code; -1 if killed by a signal
  std::string out;  // standard output
  std::string err;  // standard error
};

// Runs `<build>/budvln <args>` through the shell and captures its output.
CommandResult RunBudvln(const std::string& args);
// Runs a shell command and captures its output.
CommandResult RunShell(const std::string& command);

// Number of '\n' in s.
int CountLines(const std::string& s);

// Writes text to a file (creating parent directories).
void WriteText(const std::filesystem::path& path, const std::string& text);

// A DDS domain id in [lo, hi] that no other process (and no earlier call in
// this one) holds: the id's lock file under <temp>/budvln-test-domains is
// locked (flock, exclusive) until this process exits, so tests that ctest
// runs in parallel never share a domain, whatever their pids. (A domain
// picked from the pid alone collided now and then: two learners on one
// domain take each other's actors and the run never ends.) The search
// starts at a pid-derived id so processes rarely probe the same files.
// Aborts the test binary when every id in the range is taken.
int ReserveDomainId(int lo, int hi);

}  // namespace budvln::testing
