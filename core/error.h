#pragma once

// Errors of the org suite.
//
// Libraries never abort: a broken contract or bad input throws one of these,
// with enough context (file, line or key, what was expected) for a user to
// fix the input without reading the code. The `org` command maps them to
// exit codes: UsageError -> 2, any other Error -> 1.

#include <sstream>
#include <stdexcept>
#include <string>

namespace org {

// Base of every error the suite throws on purpose.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// The command line or an option struct was wrong (exit code 2).
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(message) {}
};

// A file broke its format contract (formats.md). The message reads
// "<file>:<line>: <what>" or "<file>: key '<key>': <what>".
class FormatError : public Error {
 public:
  FormatError(const std::string& file, int line, const std::string& what);
  FormatError(const std::string& file, const std::string& key, const std::string& what);
  // "<file>:<line>: key '<key>': <what>" (YAML keys whose position is known).
  FormatError(const std::string& file, int line, const std::string& key, const std::string& what);

  const std::string& file() const { return file_; }
  int line() const { return line_; }          // 0 when not line based
  const std::string& key() const { return key_; }  // empty when line based
  const std::string& what_expected() const { return what_; }

 private:
  std::string file_;
  int line_ = 0;
  std::string key_;
  std::string what_;
};

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* condition,
                                    const std::string& message);
}  // namespace internal

}  // namespace org

// ORG_CHECK(cond) << "context"; throws org::Error("[file:line] Check failed: cond context").
// Use for contract violations (programming errors and impossible states).
#define ORG_CHECK(condition)                                                         \
  if (condition) {                                                                   \
  } else /* NOLINT */                                                                \
    ::org::internal::CheckMessage(__FILE__, __LINE__, #condition).stream()

#define ORG_CHECK_GT(a, b) ORG_CHECK((a) > (b)) << "(" << (a) << " vs " << (b) << ") "
#define ORG_CHECK_GE(a, b) ORG_CHECK((a) >= (b)) << "(" << (a) << " vs " << (b) << ") "
#define ORG_CHECK_LT(a, b) ORG_CHECK((a) < (b)) << "(" << (a) << " vs " << (b) << ") "
#define ORG_CHECK_LE(a, b) ORG_CHECK((a) <= (b)) << "(" << (a) << " vs " << (b) << ") "
#define ORG_CHECK_EQ(a, b) ORG_CHECK((a) == (b)) << "(" << (a) << " vs " << (b) << ") "

namespace org::internal {
// Collects the streamed message of a failed check and throws when destroyed.
class CheckMessage {
 public:
  CheckMessage(const char* file, int line, const char* condition)
      : file_(file), line_(line), condition_(condition) {}
  [[noreturn]] ~CheckMessage() noexcept(false) {
    ThrowCheckFailure(file_, line_, condition_, stream_.str());
  }
  std::ostream& stream() { return stream_; }

 private:
  const char* file_;
  int line_;
  const char* condition_;
  std::ostringstream stream_;
};
}  // namespace org::internal
