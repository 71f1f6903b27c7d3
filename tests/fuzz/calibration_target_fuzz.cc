// libFuzzer target: target.yaml (capture/dataset/calibration_target.h,
// Kalibr's format). Only org::Error may escape.
#include "capture/dataset/calibration_target.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    org::CalibrationTarget::Parse(org::fuzz::Text(data, size), "target.yaml");
  } catch (const org::Error&) {
  }
  return 0;
}
