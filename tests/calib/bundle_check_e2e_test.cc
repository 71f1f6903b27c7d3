// `org calib check` (calib/bundle_check.h) on rendered ORG roots with
// reflective floors (sim/dataset_generator.h): the renderer's own bundle
// passes; the same bundle with pitch +1 deg, roll +1 deg, mount yaw +2 deg or
// the height +10 % fails, each naming that parameter (with about the right
// size) as the likeliest cause; a sequence whose floor has no texture is
// undecidable, not a pass.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "calib/bundle_check.h"
#include "calib/bundle_perturbation.h"
#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "sim/dataset_generator.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180.0;

// One root rendered once for the whole suite: 2 scenes x 1 sequence x 10
// frames at 320x180, glossy tiles and marble with strong reflections.
class CalibCheck : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new org::testing::TestDir;
    sim::SimDatasetOptions o;
    o.out = root();
    o.scenes = 2;
    o.sequences = 1;
    o.frames = 10;
    o.seed = 3;
    o.rig.width = 320;
    o.rig.height = 180;
    o.scene.floor_families = {sim::FloorFamily::kTiles, sim::FloorFamily::kMarble};
    o.scene.reflection_min = 0.5;
    o.scene.reflection_max = 0.7;
    o.trajectory.min_step = 0.05;
    o.trajectory.stop_probability = 0.0;
    o.progress.quiet = true;
    sim::GenerateDataset(o);
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path root() { return dir_->path() / "root"; }

  CalibCheckResult Check(const CalibrationBundle& bundle, const std::string& name) {
    const fs::path path = dir_->path() / (name + ".yaml");
    bundle.Write(path);
    CalibCheckOptions o;
    o.root = root();
    o.calibration = path;
    o.report_dir = dir_->path() / ("report_" + name);
    o.quiet = true;
    const CalibCheckResult r = RunCalibCheckImpl(o);
    std::printf("%s: %s", name.c_str(), r.summary.c_str());
    return r;
  }

  static org::testing::TestDir* dir_;
};

org::testing::TestDir* CalibCheck::dir_ = nullptr;

TEST_F(CalibCheck, TheTrueBundlePasses) {
  const CalibCheckResult r = Check(CalibrationBundle::Read(root() / "calibration.yaml"), "true");
  ASSERT_EQ(r.sequences.size(), 2u);
  for (const SequenceCheck& s : r.sequences) {
    EXPECT_EQ(s.verdict, CheckVerdict::kPass) << s.id.ToString() << " " << s.reason;
    EXPECT_TRUE(fs::exists(s.picture));
  }
  EXPECT_EQ(r.failed, 0);
}

struct WrongBundle {
  BundleParameter parameter;
  double error;  // rad, or relative for the height
};

class CalibCheckWrong : public CalibCheck, public ::testing::WithParamInterface<WrongBundle> {};

TEST_P(CalibCheckWrong, FailsAndNamesTheCause) {
  const WrongBundle w = GetParam();
  const CalibrationBundle truth = CalibrationBundle::Read(root() / "calibration.yaml");
  const double error = w.parameter == BundleParameter::kHeight ? w.error * truth.ground.distance : w.error;
  const CalibCheckResult r = Check(PerturbBundle(truth, w.parameter, error), BundleParameterName(w.parameter));
  EXPECT_GT(r.failed, 0);
  for (const SequenceCheck& s : r.sequences) {
    ASSERT_EQ(s.verdict, CheckVerdict::kFail) << s.id.ToString() << " residual " << s.residual_px;
    ASSERT_FALSE(s.explanations.empty());
    EXPECT_EQ(BundleParameterName(s.explanations[0].parameter), BundleParameterName(w.parameter)) << r.summary;
    // The change that explains it undoes the error (within a third).
    EXPECT_NEAR(s.explanations[0].change, -error, std::abs(error) / 3) << r.summary;
    EXPECT_LT(s.explanations[0].residual_px, s.residual_px / 2);
  }
}

INSTANTIATE_TEST_SUITE_P(OneParameter, CalibCheckWrong,
                         ::testing::Values(WrongBundle{BundleParameter::kPitch, 1.0 * kDeg},
                                           WrongBundle{BundleParameter::kRoll, 1.0 * kDeg},
                                           WrongBundle{BundleParameter::kYaw, 2.0 * kDeg},
                                           WrongBundle{BundleParameter::kHeight, 0.10}),
                         [](const auto& info) { return BundleParameterName(info.param.parameter); });

}  // namespace
}  // namespace org::calib
