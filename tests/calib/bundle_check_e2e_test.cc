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
// frames at 640x360, tiles and marble floors with reflection strength
// 0.2-0.45 (the mirror images of walls and lights are plain in them).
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
    o.rig.width = 640;
    o.rig.height = 360;
    o.scene.floor_families = {sim::FloorFamily::kTiles, sim::FloorFamily::kMarble};
    o.scene.reflection_min = 0.2;
    o.scene.reflection_max = 0.45;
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

// Seed 3 renders a corridor drive and an office sequence that only turns in
// place: the turn cannot tell the floor from its mirror images (a rotation
// moves both alike), so that sequence is undecidable whatever the bundle.
TEST_F(CalibCheck, TheTrueBundlePasses) {
  const CalibCheckResult r = Check(CalibrationBundle::Read(root() / "calibration.yaml"), "true");
  ASSERT_EQ(r.sequences.size(), 2u);
  EXPECT_EQ(r.sequences[0].verdict, CheckVerdict::kPass) << r.summary;
  EXPECT_TRUE(fs::exists(r.sequences[0].picture));
  EXPECT_EQ(r.sequences[1].verdict, CheckVerdict::kUndecidable) << r.summary;
  EXPECT_THAT(r.sequences[1].reason, HasSubstr("turns in place"));
  EXPECT_EQ(r.failed, 0);
}

// Without labels the floor is the image below the horizon (within 8 m):
// walls, furniture and obstacles come in, and the robust fit keeps them out.
TEST_F(CalibCheck, WithoutLabelsTheFloorIsBelowTheHorizon) {
  const fs::path copy = dir_->path() / "unlabelled";
  fs::copy(root(), copy, fs::copy_options::recursive);
  fs::remove_all(copy / "gtCoarse_Segmentation");
  CalibCheckOptions o;
  o.root = copy;
  o.quiet = true;
  const CalibCheckResult r = RunCalibCheckImpl(o);
  std::printf("unlabelled: %s", r.summary.c_str());
  EXPECT_EQ(r.passed, 1) << r.summary;
  EXPECT_EQ(r.failed, 0) << r.summary;
  CalibCheckOptions wrong = o;
  PerturbBundle(CalibrationBundle::Read(copy / "calibration.yaml"), BundleParameter::kPitch, 1.0 * kDeg)
      .Write(dir_->path() / "unlabelled_pitch.yaml");
  wrong.calibration = dir_->path() / "unlabelled_pitch.yaml";
  const CalibCheckResult w = RunCalibCheckImpl(wrong);
  std::printf("unlabelled, pitch +1 deg: %s", w.summary.c_str());
  ASSERT_EQ(w.failed, 1) << w.summary;
  EXPECT_EQ(BundleParameterName(w.sequences[0].explanations.at(0).parameter), "pitch") << w.summary;
}

// The same drives over a floor without texture (and so without
// reflections): every floor pixel one grey level plus sensor noise.
TEST_F(CalibCheck, AnUntexturedFloorIsUndecidable) {
  const fs::path copy = dir_->path() / "untextured";
  fs::copy(root(), copy, fs::copy_options::recursive);
  const Dataset dataset = Dataset::Open(copy);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  for (const SequenceId& id : dataset.Sequences()) {
    const Sequence seq = Sequence::Open(copy, id);
    for (size_t i = 0; i < seq.size(); ++i) {
      cv::Mat image = seq.ReadImage(i);
      const cv::Mat label = *seq.ReadLabel(i);
      for (int v = 0; v < image.rows; ++v) {
        for (int u = 0; u < image.cols; ++u) {
          if (label.at<uint8_t>(v, u) != 1) continue;
          const uint8_t g = cv::saturate_cast<uint8_t>(140.0f + noise(rng));
          image.at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, g);
        }
      }
      cv::imwrite(seq.frames()[i].image_path.string(), image);
    }
  }
  CalibCheckOptions o;
  o.root = copy;
  o.quiet = true;
  const CalibCheckResult r = RunCalibCheckImpl(o);
  std::printf("untextured: %s", r.summary.c_str());
  EXPECT_EQ(r.undecidable, 2) << r.summary;
  EXPECT_THAT(r.sequences[0].reason, HasSubstr("too little floor texture"));
  EXPECT_EQ(r.passed, 0);
  EXPECT_EQ(r.failed, 0);
  EXPECT_THAT(r.summary, HasSubstr("nothing could be checked"));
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
  EXPECT_EQ(r.failed, 1);
  for (const SequenceCheck& s : r.sequences) {
    if (s.verdict == CheckVerdict::kUndecidable) continue;  // the turn in place
    ASSERT_EQ(s.verdict, CheckVerdict::kFail) << s.id.ToString() << " residual " << s.residual_px;
    ASSERT_FALSE(s.explanations.empty());
    EXPECT_EQ(BundleParameterName(s.explanations[0].parameter), BundleParameterName(w.parameter)) << r.summary;
    // The change that explains it undoes the error (within a third).
    EXPECT_NEAR(s.explanations[0].change, -error, std::abs(error) / 3) << r.summary;
    // ... and the bundle so changed would pass.
    EXPECT_LE(s.explanations[0].residual_px, CalibCheckOptions().max_residual_px) << r.summary;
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
