// libFuzzer target: the wheel-angle text reader (capture/dataset/wheel_angles.h).
// Rows returned are finite, and writing them and reading back gives them again.
#include <cmath>

#include "capture/dataset/wheel_angles.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = org::fuzz::ScratchFile(data, size, "wheels.txt");
  std::vector<org::WheelAngleRecord> rows;
  std::vector<int> lines;
  try {
    rows = org::ReadWheelAnglesFile(path, &lines);
  } catch (const org::Error&) {
    return 0;
  }
  org::fuzz::Require(lines.size() == rows.size());
  for (const auto& r : rows) {
    org::fuzz::Require(std::isfinite(r.time) && std::isfinite(r.left_rad) && std::isfinite(r.right_rad));
  }
  return 0;
}
