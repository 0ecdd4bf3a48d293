// Error policy of budvln (one policy for every layer, see docs/design.md):
//
//  * Expected failures (a bad config value, an unreadable or malformed file, a
//    malformed network sample, an unreachable goal) are reported with
//    budvln::Error, thrown at the seam where they are detected. Its message is
//    one line that names the file, key or field; the `budvln` command prints it
//    as "budvln: error: <message>" and exits non-zero. Code that handles many
//    independent inputs (a learner receiving samples) catches it per input,
//    counts it and goes on.
//  * Broken invariants (a programming error) are checked always-on with
//    BUDVLN_CHECK*, which prints file, line and the failed condition and
//    aborts. They are never used for input validation.
//  * Exceptions and error codes of third-party libraries (yaml-cpp, Fast DDS,
//    Embree, OpenCV, tinygltf) are converted to Error where we call them.
#pragma once

#include <spdlog/fmt/fmt.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace budvln {

// `text` with control characters (newlines, NUL, escape sequences of a
// malicious or corrupt file echoed back in a message) written as \n, \xNN,
// so that a message stays one line and cannot drive the terminal.
std::string OneLine(std::string_view text);

// An expected failure with a one-line, user-facing message (control
// characters in it are escaped: OneLine). Thread-compatible.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(OneLine(message)) {}
};

// Throws Error with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void Fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

namespace internal {

// Collects the streamed message of a failed check and aborts when destroyed.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  [[noreturn]] ~CheckFailure();
  std::ostream& stream() { return stream_; }

 private:
  std::ostringstream stream_;
};

// Lets `BUDVLN_CHECK(x) << ...` be an expression of type void in both arms.
struct Voidify {
  void operator&(std::ostream&) {}
};

}  // namespace internal
}  // namespace budvln

// Always-on invariant check: BUDVLN_CHECK(ptr != nullptr) << "context";
// Unparenthesised on purpose: the caller's `<< ...` must bind to the
// stream, inside the conditional.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define BUDVLN_CHECK(condition)                 \
  (condition) ? (void)0                         \
              : ::budvln::internal::Voidify() & \
                    ::budvln::internal::CheckFailure(__FILE__, __LINE__, #condition).stream()
// NOLINTEND(bugprone-macro-parentheses)

#define BUDVLN_CHECK_OP_(a, op, b) BUDVLN_CHECK((a)op(b)) << "(" << (a) << " vs " << (b) << ") "

#define BUDVLN_CHECK_EQ(a, b) BUDVLN_CHECK_OP_(a, ==, b)
#define BUDVLN_CHECK_NE(a, b) BUDVLN_CHECK_OP_(a, !=, b)
#define BUDVLN_CHECK_LT(a, b) BUDVLN_CHECK_OP_(a, <, b)
#define BUDVLN_CHECK_LE(a, b) BUDVLN_CHECK_OP_(a, <=, b)
#define BUDVLN_CHECK_GT(a, b) BUDVLN_CHECK_OP_(a, >, b)
#define BUDVLN_CHECK_GE(a, b) BUDVLN_CHECK_OP_(a, >=, b)
