#include "detect/trainer.h"

#include <gtest/gtest.h>

namespace org::detect {
namespace {

BoxGeometry Geometry(int tracked, float confidence) {
  BoxGeometry g;
  g.num_points = 10;
  g.num_tracked = tracked;
  g.confidence = confidence;
  return g;
}

// The geometry forests learn only the boxes AGR+AR scores with them: a box
// whose points were lost or drift (confidence < tau_gc) is scored by AR at
// detection, so it must not shape AGR in training either.
TEST(Trainer, GeometryForestsTrainOnTheBoxesTheyScore) {
  EXPECT_TRUE(TrainsGeometryForest(Geometry(5, 0.5f), 0.1));
  EXPECT_FALSE(TrainsGeometryForest(Geometry(5, 0.05f), 0.1));
  EXPECT_FALSE(TrainsGeometryForest(Geometry(0, 0.5f), 0.1));  // no tracked point: no geometry
  EXPECT_TRUE(TrainsGeometryForest(Geometry(5, 0.05f), 0.0));
}

// TrainFromSet trains AGR on the flagged samples only and AR on all.
TEST(Trainer, TrainFromSetSplitsTheSamples) {
  TrainingSet set;
  set.all.num_features = kNumBoxFeatures;
  BoxFeatureVector x{};
  for (int i = 0; i < 40; ++i) {
    x[0] = static_cast<float>(i);
    set.all.Add(x.data(), i < 20 ? 0.0f : 0.8f);
    set.has_geometry.push_back(i % 2);
  }
  TrainOptions options;
  options.forest.num_trees = 3;
  options.quiet = true;
  TrainSummary summary;
  const ObstacleModel model = TrainFromSet(set, options, &summary);
  EXPECT_EQ(summary.samples_ar, 40u);
  EXPECT_EQ(summary.samples_agr, 20u);
  EXPECT_TRUE(model.Has(kForestAR));
  EXPECT_TRUE(model.Has(kForestAGR));
}

}  // namespace
}  // namespace org::detect
