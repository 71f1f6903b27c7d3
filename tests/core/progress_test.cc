#include "core/progress.h"

#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace org {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

TEST(Progress, PlainModePrintsPeriodicAndFinalLines) {
  ::testing::internal::CaptureStderr();
  {
    ProgressOptions options;
    options.force_tty = 0;
    options.interval_s = 0.0;  // a line per Add
    Progress progress("frames", 4, options);
    for (int i = 0; i < 4; ++i) progress.Add(1, i == 3 ? "last" : "");
  }
  const std::vector<std::string> lines = Lines(::testing::internal::GetCapturedStderr());
  ASSERT_EQ(lines.size(), 5u);  // 4 periodic + final
  EXPECT_THAT(lines[0], StartsWith("frames 1/4 ( 25%)"));
  EXPECT_THAT(lines[0], HasSubstr("/s"));
  EXPECT_THAT(lines[3], HasSubstr("4/4 (100%)"));
  EXPECT_THAT(lines[3], HasSubstr("last"));
  EXPECT_THAT(lines[4], HasSubstr("done in"));
  for (const auto& l : lines) EXPECT_EQ(l.find('\r'), std::string::npos);
}

TEST(Progress, QuietPrintsNothingAndUnknownTotalCounts) {
  ::testing::internal::CaptureStderr();
  {
    ProgressOptions options;
    options.quiet = true;
    Progress p("x", 10, options);
    p.Add(10);
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ::testing::internal::CaptureStderr();
  {
    ProgressOptions options;
    options.force_tty = 0;
    Progress p("items", 0, options);
    p.Add(3);
    p.Finish();
    p.Finish();  // idempotent
    EXPECT_EQ(p.done(), 3u);
  }
  const auto lines = Lines(::testing::internal::GetCapturedStderr());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_THAT(lines[0], StartsWith("items 3 "));
}

TEST(Progress, CountsFromManyThreads) {
  ProgressOptions options;
  options.quiet = true;
  Progress p("t", 4000, options);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) p.Add();
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(p.done(), 4000u);
}

TEST(Progress, FormatDuration) {
  EXPECT_EQ(FormatDuration(12.34), "12.3s");
  EXPECT_EQ(FormatDuration(185), "3m05s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
  EXPECT_EQ(FormatDuration(-1), "?");
}

}  // namespace
}  // namespace org
