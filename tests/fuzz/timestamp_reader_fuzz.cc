// libFuzzer target: the timestamp text reader (capture/dataset/sequence.h),
// throwing and collecting forms; they must agree on whether there is a problem.
#include <cmath>

#include "capture/dataset/sequence.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = org::fuzz::ScratchFile(data, size, "timestamps.txt");
  std::vector<std::string> problems;
  std::vector<int> lines;
  const auto rows = org::ReadTimestampFile(path, &problems, &lines);
  org::fuzz::Require(lines.size() == rows.size());
  for (const auto& r : rows) org::fuzz::Require(std::isfinite(r.image_time) && std::isfinite(r.odometry_time));
  try {
    const auto strict = org::ReadTimestampFile(path);
    org::fuzz::Require(problems.empty() && strict.size() == rows.size());
  } catch (const org::Error&) {
    org::fuzz::Require(!problems.empty());
  }
  return 0;
}
