#include "detect/obstacle_model.h"

#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "detect/detector.h"
#include "tests/support/test_dir.h"

namespace org::detect {
namespace {

// A serialised model as a file written before `text` (a line of the info
// text) existed: the text cut out and the info text's length, after magic
// and version, shortened to match. Empty when the text is not there.
std::string WithoutInfoText(std::string bytes, const std::string& text) {
  const size_t at = bytes.find(text);
  if (at == std::string::npos) return {};
  bytes.erase(at, text.size());
  uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  length -= static_cast<uint32_t>(text.size());
  std::memcpy(bytes.data() + 12, &length, 4);
  return bytes;
}

NamedForest TrainOn(const std::string& name, uint64_t seed) {
  NamedForest f;
  f.feature_indices = FeatureIndicesOf(name);
  RegressionData d;
  d.num_features = static_cast<int>(f.feature_indices.size());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> row(d.num_features);
  for (int i = 0; i < 100; ++i) {
    for (float& v : row) v = u(rng);
    d.Add(row.data(), row[0] * row[1]);
  }
  ForestOptions options;
  options.num_trees = 5;
  f.forest = RegressionForest::Train(d, options, &f.summary);
  return f;
}

TEST(ObstacleModel, FeatureIndicesOfTheNamedForests) {
  EXPECT_EQ(FeatureIndicesOf(kForestAGR).size(), 24u);
  // AR: everything but the parallax features 17, 18, 23 (the floor position 19..22 included).
  const auto ar = FeatureIndicesOf(kForestAR);
  ASSERT_EQ(ar.size(), 21u);
  EXPECT_EQ(ar[16], 16);
  EXPECT_EQ(ar[17], kFirstFloorPositionFeature);
  EXPECT_EQ(ar.back(), kLastFloorPositionFeature);
  // Without the parallax's size: neither the pixel error 17 nor the height 23.
  const auto no_he = FeatureIndicesOf(kForestAGRNoHomographyError);
  ASSERT_EQ(no_he.size(), 22u);
  EXPECT_EQ(no_he[17], kFeatureDeviationAngle);
  EXPECT_EQ(no_he.back(), kLastFloorPositionFeature);
  const auto no_da = FeatureIndicesOf(kForestAGRNoDeviationAngle);
  ASSERT_EQ(no_da.size(), 23u);
  EXPECT_EQ(no_da[17], kFeatureHomographyError);
  EXPECT_EQ(no_da.back(), kFeatureParallaxHeight);
  EXPECT_THROW(FeatureIndicesOf("XYZ"), Error);
}

TEST(ObstacleModel, SaveLoadRoundTrip) {
  testing::TestDir dir;
  ObstacleModel model;
  model.info.working_width = 320;
  model.info.min_travel_m = 0.1;
  model.info.notes = "test";
  model.SetForest(kForestAR, TrainOn(kForestAR, 1));
  model.SetForest(kForestAGR, TrainOn(kForestAGR, 2));
  model.Save(dir / "m.orgmodel");
  const ObstacleModel back = ObstacleModel::Load(dir / "m.orgmodel");
  EXPECT_EQ(back.info.working_width, 320);
  EXPECT_DOUBLE_EQ(back.info.min_travel_m, 0.1);
  EXPECT_EQ(back.info.notes, "test");
  EXPECT_FLOAT_EQ(back.info.proposal_kappa, 1.7f);  // the default, written and read
  EXPECT_EQ(back.ForestNames(), model.ForestNames());
  BoxFeatureVector f;
  for (int i = 0; i < kNumBoxFeatures; ++i) f[i] = 0.05f * i;
  EXPECT_EQ(back.Predict(kForestAR, f), model.Predict(kForestAR, f));
  EXPECT_EQ(back.Predict(kForestAGR, f), model.Predict(kForestAGR, f));
  EXPECT_THROW(back.Forest(kForestAGRNoDeviationAngle), Error);
}

// The proposals' kappa travels with the model, and detection uses it.
TEST(ObstacleModel, ProposalKappaRoundTripAndDetectorOptions) {
  testing::TestDir dir;
  ObstacleModel model;
  model.info.proposal_kappa = 1.5f;
  model.SetForest(kForestAR, TrainOn(kForestAR, 1));
  model.Save(dir / "k.orgmodel");
  const ObstacleModel back = ObstacleModel::Load(dir / "k.orgmodel");
  EXPECT_FLOAT_EQ(back.info.proposal_kappa, 1.5f);
  EXPECT_FLOAT_EQ(DetectorOptions::FromModel(back).proposals.kappa, 1.5f);
}

// So do the refinement options of issue 14/15 and the mirror splits (off in
// files without them).
TEST(ObstacleModel, ProposalRefinementRoundTripAndDetectorOptions) {
  testing::TestDir dir;
  ObstacleModel model;
  model.SetForest(kForestAR, TrainOn(kForestAR, 1));
  model.Save(dir / "off.orgmodel");
  const ObstacleModel off = ObstacleModel::Load(dir / "off.orgmodel");
  EXPECT_FALSE(off.info.proposal_refine_at_least_max_boxes);
  EXPECT_FALSE(off.info.proposal_refine_best_direction);
  EXPECT_EQ(off.info.proposal_mirror_splits, 0);
  EXPECT_EQ(off.info.proposal_large_boxes, 0);
  model.info.proposal_refine_at_least_max_boxes = true;
  model.info.proposal_refine_best_direction = true;
  model.info.proposal_mirror_splits = 700;
  model.info.proposal_large_boxes = 250;
  model.info.proposal_large_min_side = 0.2f;
  model.Save(dir / "on.orgmodel");
  const DetectorOptions on = DetectorOptions::FromModel(ObstacleModel::Load(dir / "on.orgmodel"));
  EXPECT_TRUE(on.proposals.refine_at_least_max_boxes);
  EXPECT_TRUE(on.proposals.refine_best_direction);
  EXPECT_EQ(on.proposals.mirror_splits, 700);
  EXPECT_EQ(on.proposals.large_boxes, 250);
  EXPECT_FLOAT_EQ(on.proposals.large_min_side, 0.2f);
  model.info.proposal_large_min_side = 0.f;
  model.Save(dir / "bad.orgmodel");
  EXPECT_THROW(ObstacleModel::Load(dir / "bad.orgmodel"), FormatError);
}

// The tracker's start at the floor prediction and its retry from x travel
// with the model: new training turns the start on, a model without them
// (older files) tracks from x, without retries.
TEST(ObstacleModel, TrackerStartRoundTripAndDetectorOptions) {
  EXPECT_TRUE(TrackerOptions().start_at_floor_prediction);
  testing::TestDir dir;
  ObstacleModel model;
  model.SetForest(kForestAR, TrainOn(kForestAR, 1));
  EXPECT_FALSE(DetectorOptions::FromModel(model).tracker.start_at_floor_prediction);
  EXPECT_EQ(DetectorOptions::FromModel(model).tracker.retry_from_x_fb_px, 0.f);
  model.info.tracker_starts_at_floor_prediction = true;
  model.info.tracker_retry_from_x_fb_px = 1.5f;
  model.Save(dir / "on.orgmodel");
  const ObstacleModel back = ObstacleModel::Load(dir / "on.orgmodel");
  EXPECT_TRUE(back.info.tracker_starts_at_floor_prediction);
  EXPECT_TRUE(DetectorOptions::FromModel(back).tracker.start_at_floor_prediction);
  EXPECT_FLOAT_EQ(DetectorOptions::FromModel(back).tracker.retry_from_x_fb_px, 1.5f);
  // The number of tracked points: 3000 unless the model says otherwise.
  EXPECT_EQ(DetectorOptions::FromModel(model).tracker.max_points, 3000);
  model.info.tracker_max_points = 4500;
  EXPECT_EQ(DetectorOptions::FromModel(ObstacleModel::Deserialize(model.Serialize(), "m")).tracker.max_points, 4500);
  model.info.tracker_max_points = -1;
  EXPECT_THROW(ObstacleModel::Deserialize(model.Serialize(), "m"), FormatError);
}

// The yaw refinement travels with the model: new training turns it on, a
// file written before it existed (no key) was trained without it.
TEST(ObstacleModel, YawRefinementRoundTripAndOlderFilesGoWithout) {
  EXPECT_TRUE(YawRefinementOptions().enabled);
  ObstacleModel model;
  model.SetForest(kForestAR, TrainOn(kForestAR, 1));
  model.info.yaw_refinement = true;
  const std::string bytes = model.Serialize();
  EXPECT_TRUE(DetectorOptions::FromModel(ObstacleModel::Deserialize(bytes, "m")).yaw_refinement.enabled);
  const std::string older = WithoutInfoText(bytes, "\nyaw_refinement: true");  // the info text's last key
  ASSERT_FALSE(older.empty());
  EXPECT_FALSE(DetectorOptions::FromModel(ObstacleModel::Deserialize(older, "m")).yaw_refinement.enabled);
}

// The geometry proposals travel with the model; a file written before they
// existed was trained without them.
TEST(ObstacleModel, GeometryProposalsRoundTripAndOlderFilesGoWithout) {
  ObstacleModel model;
  model.SetForest(kForestAR, TrainOn(kForestAR, 1));
  model.info.geometry_proposals = true;
  const std::string bytes = model.Serialize();
  EXPECT_TRUE(DetectorOptions::FromModel(ObstacleModel::Deserialize(bytes, "m")).geometry_proposals.enabled);
  const std::string older = WithoutInfoText(bytes, "\ngeometry_proposals: true");
  ASSERT_FALSE(older.empty());
  EXPECT_FALSE(DetectorOptions::FromModel(ObstacleModel::Deserialize(older, "m")).geometry_proposals.enabled);
}

// The routing cut and the AGR forest's training cut: a file written before
// they were recorded used the authors' 0.1 for both; a negative one is refused.
TEST(ObstacleModel, ConfidenceCutsRoundTripAndOlderFilesMeanTheAuthors) {
  ObstacleModel model;
  model.SetForest(kForestAR, TrainOn(kForestAR, 1));
  model.info.confidence_threshold = 0;
  model.info.agr_min_confidence = 0.25;
  const ObstacleModel back = ObstacleModel::Deserialize(model.Serialize(), "m");
  EXPECT_DOUBLE_EQ(back.info.confidence_threshold, 0.0);
  EXPECT_DOUBLE_EQ(back.info.agr_min_confidence, 0.25);
  EXPECT_DOUBLE_EQ(DetectorOptions::FromModel(back).confidence_threshold, 0.0);
  const std::string older = WithoutInfoText(
      WithoutInfoText(model.Serialize(), "confidence_threshold: 0\n"), "agr_min_confidence: 0.25\n");
  ASSERT_FALSE(older.empty());
  const ObstacleModel old = ObstacleModel::Deserialize(older, "old.orgmodel");
  EXPECT_DOUBLE_EQ(old.info.confidence_threshold, 0.1);
  EXPECT_DOUBLE_EQ(old.info.agr_min_confidence, 0.1);
  EXPECT_DOUBLE_EQ(DetectorOptions::FromModel(old).confidence_threshold, 0.1);
  model.info.confidence_threshold = -0.1;
  try {
    ObstacleModel::Deserialize(model.Serialize(), "bad.orgmodel");
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("info.confidence_threshold"), std::string::npos) << e.what();
  }
}

TEST(ObstacleModel, TrackingWidthRoundTripsAndDefaultsToZero) {
  ObstacleModel model;
  model.info.tracking_width = 1280;
  model.SetForest(kForestAR, TrainOn(kForestAR, 4));
  EXPECT_EQ(ObstacleModel::Deserialize(model.Serialize(), "m").info.tracking_width, 1280);
  // A file written before the field existed: the info text without it.
  model.info.tracking_width = 0;
  const std::string bytes = WithoutInfoText(model.Serialize(), "tracking_width: 0\n");
  ASSERT_FALSE(bytes.empty());
  const ObstacleModel old = ObstacleModel::Deserialize(bytes, "old.orgmodel");
  EXPECT_EQ(old.info.tracking_width, 0);
  EXPECT_EQ(old.ForestNames(), model.ForestNames());
}

TEST(ObstacleModel, LoadNamesTheFileOnBadData) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "bad.orgmodel", "NOTAMODEL.....");
  try {
    ObstacleModel::Load(dir / "bad.orgmodel");
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.orgmodel"), std::string::npos) << e.what();
  }
  ObstacleModel model;
  model.SetForest(kForestAR, TrainOn(kForestAR, 3));
  std::string bytes = model.Serialize();
  bytes.resize(bytes.size() / 2);
  EXPECT_THROW(ObstacleModel::Deserialize(bytes, "half.orgmodel"), FormatError);
}

}  // namespace
}  // namespace org::detect
