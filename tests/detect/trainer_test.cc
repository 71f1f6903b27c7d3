#include "detect/trainer.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "core/logging.h"
#include "sim/sim_sequence.h"
#include "tests/support/test_dir.h"

namespace org::detect {
namespace {

BoxGeometry Geometry(int tracked, float confidence) {
  BoxGeometry g;
  g.num_points = 10;
  g.num_tracked = tracked;
  g.confidence = confidence;
  return g;
}

// The geometry forests learn only the boxes of reliable geometry: a box
// whose points were lost or drift (confidence < agr_min_confidence) must not
// shape AGR. Detection then lets AGR score every box with geometry (the
// model's routing cut is 0), the paper's routing cut stays available.
TEST(Trainer, GeometryForestsTrainOnReliableGeometryAndScoreAllOfIt) {
  EXPECT_DOUBLE_EQ(TrainOptions().agr_min_confidence, 0.1);
  EXPECT_DOUBLE_EQ(TrainOptions().detector.confidence_threshold, 0.0);
  EXPECT_DOUBLE_EQ(DetectorOptions().confidence_threshold, 0.1);  // the authors' routing, and older models'

  EXPECT_TRUE(TrainsGeometryForest(Geometry(5, 0.5f), 0.1));
  EXPECT_FALSE(TrainsGeometryForest(Geometry(5, 0.05f), 0.1));
  EXPECT_FALSE(TrainsGeometryForest(Geometry(0, 0.5f), 0.1));  // no tracked point: no geometry
  EXPECT_TRUE(TrainsGeometryForest(Geometry(5, 0.05f), 0.0));
}

// 40 samples, the upper half positive, every second one with geometry;
// feature 0 counts them, feature 7 cycles 0, 1, 2.
TrainingSet SmallSet() {
  TrainingSet set;
  set.all.num_features = kNumBoxFeatures;
  BoxFeatureVector x{};
  for (int i = 0; i < 40; ++i) {
    x[0] = static_cast<float>(i);
    x[7] = static_cast<float>(i % 3);
    set.all.Add(x.data(), i < 20 ? 0.0f : 0.8f);
    set.has_geometry.push_back(i % 2);
  }
  return set;
}

// TrainFromSet trains AGR on the flagged samples only and AR on all; by
// default the forests read the box's floor position and not its image
// position (a prior of the training rig's camera pose).
TEST(Trainer, TrainFromSetSplitsTheSamples) {
  const TrainingSet set = SmallSet();
  TrainOptions options;
  options.forest.num_trees = 3;
  options.quiet = true;
  TrainSummary summary;
  const ObstacleModel model = TrainFromSet(set, options, &summary);
  EXPECT_EQ(summary.samples_ar, 40u);
  EXPECT_EQ(summary.samples_agr, 20u);
  EXPECT_TRUE(model.Has(kForestAR));
  EXPECT_TRUE(model.Has(kForestAGR));
  for (const std::string name : {kForestAR, kForestAGR}) {
    const std::vector<int>& f = model.Forest(name).feature_indices;
    for (int i : kRigDependentFeatures) EXPECT_EQ(std::count(f.begin(), f.end(), i), 0) << name;
    EXPECT_EQ(std::count(f.begin(), f.end(), 5), 1) << name << ": the aspect ratio stays";
    for (int i = kFirstFloorPositionFeature; i <= kLastFloorPositionFeature; ++i) EXPECT_EQ(std::count(f.begin(), f.end(), i), 1) << name;
    EXPECT_EQ(std::count(f.begin(), f.end(), kFeatureParallaxHeight), name == kForestAGR ? 1 : 0) << name;
  }
  EXPECT_TRUE(model.ReadsFeatures(kFirstFloorPositionFeature, kNumBoxFeatures - 1));
  EXPECT_FALSE(model.ReadsFeatures(kFeatureCentreX, 9));
  // New models split every scored proposal for the reflections, and say so;
  // the detector on its own does not (older models: none).
  EXPECT_EQ(options.detector.proposals.mirror_splits, options.detector.max_proposals);
  EXPECT_EQ(model.info.proposal_mirror_splits, options.detector.max_proposals);
  EXPECT_EQ(DetectorOptions().proposals.mirror_splits, 0);
  // The two confidence cuts travel with the model.
  EXPECT_DOUBLE_EQ(model.info.agr_min_confidence, 0.1);
  EXPECT_DOUBLE_EQ(model.info.confidence_threshold, 0.0);
  options.agr_min_confidence = 0.6;
  options.detector.confidence_threshold = 0.1;
  TrainSummary other;
  const ObstacleModel paper = TrainFromSet(set, options, &other);
  EXPECT_DOUBLE_EQ(paper.info.agr_min_confidence, 0.6);
  EXPECT_DOUBLE_EQ(DetectorOptions::FromModel(paper).confidence_threshold, 0.1);
}

// Excluded features are read by no forest, the model says which, and the
// forests still train on the rest; an exclusion that leaves AR nothing, or
// an index out of range, is refused.
TEST(Trainer, ExcludedFeaturesAreLeftOutOfEveryForest) {
  const TrainingSet set = SmallSet();
  TrainOptions options;
  options.forest.num_trees = 3;
  options.quiet = true;
  options.excluded_features = {6, 7, 8, 9};
  TrainSummary summary;
  const ObstacleModel model = TrainFromSet(set, options, &summary);
  for (const std::string name : {kForestAR, kForestAGR}) {
    const std::vector<int>& f = model.Forest(name).feature_indices;
    for (int excluded : {6, 7, 8, 9}) EXPECT_EQ(std::count(f.begin(), f.end(), excluded), 0) << name;
  }
  EXPECT_EQ(model.Forest(kForestAR).feature_indices.size(), static_cast<size_t>(kNumBoxFeatures - 3 - 4));
  EXPECT_EQ(model.Forest(kForestAGR).feature_indices.size(), static_cast<size_t>(kNumBoxFeatures - 4));
  EXPECT_NE(model.info.notes.find("excluded features: centre_x,centre_y,width,height"), std::string::npos);
  std::string why;
  options.excluded_features = {kNumBoxFeatures};
  EXPECT_FALSE(options.Check(&why));
  options.excluded_features.clear();
  for (int i = 0; i < kNumBoxFeatures; ++i) {
    if (i != kFeatureHomographyError && i != kFeatureDeviationAngle && i != kFeatureParallaxHeight) {
      options.excluded_features.push_back(i);
    }
  }
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("AR"), std::string::npos);
}

// A labelled frame without a partner (here the first, 0 m travelled) is
// skipped by default; with unpaired_frames it adds samples for AR only, and
// the paired frames' samples stay exactly the same.
// A root without a ground plane can train a model only when every feature
// computed through it is left out: the floor position and the parallax
// height (which would otherwise be 0 in training and real in detection).
TEST(Trainer, GroundFeaturesNeedTheGroundPlane) {
  std::vector<int> excluded(kRigDependentFeatures.begin(), kRigDependentFeatures.end());
  EXPECT_TRUE(ReadsGroundFeatures(excluded));
  for (int i = kFirstFloorPositionFeature; i <= kLastFloorPositionFeature; ++i) excluded.push_back(i);
  EXPECT_TRUE(ReadsGroundFeatures(excluded)) << "the parallax height is still read";
  excluded.push_back(kFeatureParallaxHeight);
  EXPECT_FALSE(ReadsGroundFeatures(excluded));
}

TEST(Trainer, UnpairedFramesTrainOnlyTheAppearanceForest) {
  SetVerbosity(Verbosity::kQuiet);
  testing::TestDir dir;
  sim::SimSequenceSpec spec;
  spec.width = 256;
  spec.height = 144;
  spec.frames = 4;
  spec.step = 0.06;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  sim::WriteSimSequence(seq, dir.path(), {"train", seq.scene_name, "001"});
  TrainOptions options;
  options.detector.working_width = 256;
  options.detector.pairing.min_travel_m = 0.05;
  options.quiet = true;
  const TrainingSet paired_only = CollectTrainingSet({dir.path()}, options);
  options.unpaired_frames = true;
  const TrainingSet all = CollectTrainingSet({dir.path()}, options);
  EXPECT_EQ(paired_only.frames_without_pair, 1u);
  EXPECT_EQ(paired_only.frames_used, 3u);
  EXPECT_EQ(all.frames_used, 4u);
  EXPECT_GT(all.all.num_samples(), paired_only.all.num_samples());
  const auto with_geometry = [](const TrainingSet& set) { return std::count(set.has_geometry.begin(), set.has_geometry.end(), 1); };
  EXPECT_EQ(with_geometry(all), with_geometry(paired_only));
  EXPECT_GT(with_geometry(paired_only), 0);
}

// Mining rounds grow the set by what each round added, retrain, and name the
// setting in the model's notes; without rounds the set stays as it is.
TEST(Trainer, HardNegativeRoundsAddNegativesAndRetrain) {
  TrainingSet set;
  set.all.num_features = kNumBoxFeatures;
  BoxFeatureVector x{};
  for (int i = 0; i < 40; ++i) {
    x.fill(static_cast<float>(i % 2));
    set.all.Add(x.data(), i % 2 ? 0.8f : 0.0f);
    set.has_geometry.push_back(i % 4 < 2);
  }
  set.frames_used = 2;
  set.candidates.resize(2);
  for (int i = 0; i < 5; ++i) {
    x.fill(0.1f * i);
    set.candidates[0].Add(x, i % 2 == 0);
  }
  set.candidates[1].Add(x, false);  // a frame with one candidate only
  TrainOptions options;
  options.forest.num_trees = 3;
  options.quiet = true;
  options.hard_negatives = {2, 2};
  TrainSummary summary;
  const ObstacleModel model = TrainWithHardNegatives(&set, options, &summary);
  ASSERT_EQ(summary.mining.size(), 2u);
  EXPECT_EQ(summary.mining[0].mined.added, 3u);  // 2 + 1
  EXPECT_EQ(summary.mining[1].mined.added, 2u);  // 2 + 0
  EXPECT_EQ(summary.mining[0].samples_ar_before, 40u);
  EXPECT_EQ(summary.mining[1].samples_ar_after, 45u);
  EXPECT_EQ(summary.samples_ar, 45u);
  EXPECT_EQ(set.all.num_samples(), 45u);
  EXPECT_EQ(summary.forests_before_mining.size(), 2u);
  EXPECT_EQ(summary.forests.size(), 2u);
  EXPECT_EQ(summary.forests[0].summary.num_samples + summary.forests[1].summary.num_samples,
            summary.samples_ar + summary.samples_agr);
  EXPECT_NE(model.info.notes.find("hard-negative mining: 2 round(s), 2 per frame"), std::string::npos);
  EXPECT_NE(model.info.notes.find("AR 40 -> 45"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
