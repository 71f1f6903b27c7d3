// libFuzzer target: ground_pairs.yaml (capture/dataset/ground_pairs.h,
// formats.md s.6). Only org::Error may escape; pairs read are finite.
#include "capture/dataset/ground_pairs.h"
#include "core/error.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = org::fuzz::ScratchFile(data, size, "ground_pairs.yaml");
  try {
    const org::GroundPairs gp = org::GroundPairs::Read(path);
    for (const auto& p : gp.pairs) org::fuzz::Require(p.pixel_a.allFinite() && p.pixel_b.allFinite());
  } catch (const org::Error&) {
  }
  return 0;
}
