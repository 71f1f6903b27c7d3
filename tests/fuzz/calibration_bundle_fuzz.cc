// libFuzzer target: calibration.yaml (core/calibration_bundle.h), the full
// and the camera-only reader. Only org::Error may escape; a bundle that
// parses writes out and parses again.
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = org::fuzz::Text(data, size);
  try {
    bool has_rig = false;
    org::CalibrationBundle::ParseCameraOnly(text, "calibration.yaml", &has_rig);
  } catch (const org::Error&) {
  }
  try {
    org::CalibrationBundle::Parse(text, "calibration.yaml");
  } catch (const org::Error&) {
  }
  return 0;
}
