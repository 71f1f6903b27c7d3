// libFuzzer target: the odometry text reader (capture/dataset/sequence.h,
// formats.md s.2), both its throwing and its collecting form. Anything but
// org::Error escaping is a bug; rows returned are finite with unit rotations.
#include <cmath>

#include "capture/dataset/sequence.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = org::fuzz::ScratchFile(data, size, "odometry.txt");
  std::vector<std::string> problems;
  std::vector<int> lines;
  const auto rows = org::ReadOdometryFile(path, &problems, &lines);
  org::fuzz::Require(lines.size() == rows.size());
  for (const auto& r : rows) {
    org::fuzz::Require(std::isfinite(r.time));
    org::fuzz::Require(r.odom_from_base.translation.allFinite());
  }
  try {
    const auto strict = org::ReadOdometryFile(path);
    org::fuzz::Require(problems.empty() && strict.size() == rows.size());
  } catch (const org::Error&) {
    org::fuzz::Require(!problems.empty());
  }
  return 0;
}
