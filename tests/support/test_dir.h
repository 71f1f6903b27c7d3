#pragma once

// Test support shared by every test binary: temporary folders, the path of
// the built `org` command, running it, and the message an expression throws.

#include <exception>
#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <gmock/gmock.h>

namespace org::testing {

// A fresh, empty folder under the system temp dir, removed when destroyed
// (kept when ORG_KEEP_TEST_DIRS is set, for debugging).
class TestDir {
 public:
  TestDir();
  ~TestDir();
  TestDir(const TestDir&) = delete;
  TestDir& operator=(const TestDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The `org` binary under test (ctest sets ORG_BINARY); empty if unknown.
std::string OrgBinary();
// Runs a shell command; returns its exit status, stdout+stderr in *output.
int RunCommand(const std::string& command, std::string* output);

// The message of the exception `f()` throws, or "(no error)" when it throws
// none: EXPECT_THAT(ErrorOf([&] { Parse(text); }), HasSubstr("line 3")).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace org::testing

// EXPECT_THAT(a, EigenNear(b, tol)): element-wise |a - b| <= tol.
MATCHER_P2(EigenNear, expected, tolerance, "") {
  if (arg.rows() != expected.rows() || arg.cols() != expected.cols()) return false;
  const double diff = (arg - expected).cwiseAbs().maxCoeff();
  *result_listener << "max abs difference " << diff;
  return diff <= tolerance;
}
