#include "detect/probability_map.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "core/error.h"

namespace org::detect {
namespace {

// The paper's Fig. 6: three overlapping boxes; each pixel sums score / rank
// of the boxes covering it, then the map is divided by its maximum.
TEST(ProbabilityMap, WeightDecayOnThreeBoxesAsFig6) {
  const std::vector<MapBox> boxes = {{cv::Rect(0, 0, 6, 6), 0.9f},   // A
                                     {cv::Rect(3, 3, 6, 6), 0.6f},   // B
                                     {cv::Rect(5, 0, 5, 4), 0.3f}};  // C
  const cv::Mat map = WeightDecayedMap(boxes, cv::Size(10, 10));
  const float max = 0.9f + 0.6f / 2 + 0.3f / 3;  // A, B and C overlap at (5, 3)
  auto at = [&](int x, int y) { return map.at<float>(y, x); };
  EXPECT_NEAR(at(5, 3), 1.0f, 1e-6);
  EXPECT_NEAR(at(0, 0), 0.9f / max, 1e-6);                 // A only
  EXPECT_NEAR(at(4, 4), (0.9f + 0.6f / 2) / max, 1e-6);    // A, B
  EXPECT_NEAR(at(5, 1), (0.9f + 0.3f / 2) / max, 1e-6);    // A, C
  EXPECT_NEAR(at(7, 3), (0.6f + 0.3f / 2) / max, 1e-6);    // B, C
  EXPECT_NEAR(at(8, 8), 0.6f / max, 1e-6);                 // B only
  EXPECT_NEAR(at(9, 0), 0.3f / max, 1e-6);                 // C only
  EXPECT_EQ(at(0, 9), 0.0f);                               // none
}

// The detector's map (the paper's normalisation): a 2 x 2 box (4 of 2500
// px) is below the opening's area at every level and goes; the map peaks at
// 1 again.
TEST(ProbabilityMap, ObstacleMapOpensAndRenormalises) {
  const std::vector<MapBox> boxes = {{cv::Rect(40, 40, 2, 2), 0.9f}, {cv::Rect(0, 0, 20, 20), 0.6f}};
  MapOptions options;
  options.normalisation = MapNormalisation::kFrameMaximum;
  options.min_blob_share = 0.004;  // 10 px
  const cv::Mat map = ObstacleMap(boxes, cv::Size(50, 50), options);
  EXPECT_EQ(map.at<float>(40, 40), 0.0f);
  EXPECT_NEAR(map.at<float>(10, 10), 1.0f, 1e-6);
  options.min_blob_share = 0;
  const cv::Mat plain = ObstacleMap(boxes, cv::Size(50, 50), options);
  EXPECT_EQ(cv::countNonZero(plain != WeightDecayedMap(boxes, cv::Size(50, 50))), 0);
}

TEST(ProbabilityMap, SelectionThresholdNmsAndTopK) {
  const std::vector<MapBox> boxes = {{cv::Rect(0, 0, 10, 10), 0.5f},
                                     {cv::Rect(0, 0, 10, 9), 0.8f},   // IoU 0.9 with the first
                                     {cv::Rect(20, 0, 10, 10), 0.25f},  // not above 0.25
                                     {cv::Rect(40, 0, 10, 10), 0.3f},
                                     {cv::Rect(60, 0, 10, 10), 0.4f}};
  MapOptions options;
  EXPECT_EQ(SelectMapBoxes(boxes, options), (std::vector<size_t>{1, 4, 3}));
  options.top_boxes = 2;
  EXPECT_EQ(SelectMapBoxes(boxes, options), (std::vector<size_t>{1, 4}));
  options.nms_iou = 0.95f;
  EXPECT_EQ(SelectMapBoxes(boxes, options), (std::vector<size_t>{1, 0}));
}

// Three strong obstacles, each with a pile of boxes (its own box and parts
// of it, all below the NMS overlap), fill the 50 boxes of the map, and a
// weaker obstacle's box (0.4) never reaches it; the crowd limit keeps a
// few boxes per pile and lets the weak one in.
TEST(ProbabilityMap, CrowdLimitLetsAWeakObstacleIntoAFullMap) {
  std::vector<MapBox> boxes;
  for (int object = 0; object < 3; ++object) {
    const int x0 = 100 * object;
    boxes.push_back({cv::Rect(x0, 0, 60, 60), 0.9f});
    for (int part = 0; part < 16; ++part) {  // 30x30 parts on a 10-px grid: IoU <= 0.5 with each other
      boxes.push_back({cv::Rect(x0 + 10 * (part % 4), 10 * (part / 4), 30, 30), 0.85f - 0.01f * part});
    }
  }
  const size_t weak = boxes.size();
  boxes.push_back({cv::Rect(0, 200, 80, 20), 0.4f});

  MapOptions paper;
  paper.crowd_limit = 0;
  const std::vector<size_t> full = SelectMapBoxes(boxes, paper);
  ASSERT_EQ(full.size(), 50u);
  EXPECT_EQ(std::count(full.begin(), full.end(), weak), 0);

  MapOptions crowd;
  crowd.crowd_limit = 2;
  const std::vector<size_t> kept = SelectMapBoxes(boxes, crowd);
  EXPECT_EQ(std::count(kept.begin(), kept.end(), weak), 1);
  // Every pile keeps its own box and drops parts that crowd two kept boxes.
  for (int object = 0; object < 3; ++object) {
    const cv::Rect pile(100 * object, 0, 60, 60);
    const auto in_pile = std::count_if(kept.begin(), kept.end(),
                                       [&](size_t i) { return (boxes[i].box & pile).area() > 0; });
    EXPECT_GE(in_pile, 1);
    EXPECT_LE(in_pile, 12);
    EXPECT_NE(std::find(kept.begin(), kept.end(), static_cast<size_t>(17 * object)), kept.end());
  }
  // Still in decreasing score.
  for (size_t i = 1; i < kept.size(); ++i) EXPECT_GE(boxes[kept[i - 1]].score, boxes[kept[i]].score);

  crowd.crowd_limit = -1;
  std::string why;
  EXPECT_FALSE(crowd.Check(&why));
  EXPECT_NE(why.find("crowd_limit"), std::string::npos);
}

TEST(ProbabilityMap, EmptyIsZero) {
  const cv::Mat map = WeightDecayedMap({}, cv::Size(4, 3));
  EXPECT_EQ(cv::countNonZero(map), 0);
  EXPECT_NEAR(BoxIoU(cv::Rect2f(0, 0, 2, 2), cv::Rect2f(1, 0, 2, 2)), 2.0 / 6.0, 1e-9);
}

// A frame whose best box scores 0.3 (no obstacle): the paper's map still
// reaches 1.0; the variants keep the absolute score.
TEST(ProbabilityMap, VariantsKeepAbsoluteScores) {
  const std::vector<MapBox> one = {{cv::Rect(0, 0, 4, 4), 0.3f}};
  auto at = [](const cv::Mat& m, int x, int y) { return m.at<float>(y, x); };
  EXPECT_NEAR(at(WeightDecayedMap(one, cv::Size(8, 8), MapNormalisation::kFrameMaximum), 1, 1), 1.0f, 1e-6);
  EXPECT_NEAR(at(WeightDecayedMap(one, cv::Size(8, 8), MapNormalisation::kNone), 1, 1), 0.3f, 1e-6);
  EXPECT_NEAR(at(WeightDecayedMap(one, cv::Size(8, 8), MapNormalisation::kWeightedMean), 1, 1), 0.3f, 1e-6);
  // Two overlapping boxes: the raw sum 0.8 + 0.6 / 2 is clamped at 1; the
  // weighted mean is (0.8 + 0.6 / 2) / (1 + 1 / 2).
  const std::vector<MapBox> two = {{cv::Rect(0, 0, 4, 4), 0.8f}, {cv::Rect(2, 0, 4, 4), 0.6f}};
  const cv::Mat none = WeightDecayedMap(two, cv::Size(8, 8), MapNormalisation::kNone);
  EXPECT_NEAR(at(none, 3, 1), 1.0f, 1e-6);
  EXPECT_NEAR(at(none, 5, 1), 0.6f, 1e-6);
  const cv::Mat mean = WeightDecayedMap(two, cv::Size(8, 8), MapNormalisation::kWeightedMean);
  EXPECT_NEAR(at(mean, 3, 1), 1.1f / 1.5f, 1e-6);
  EXPECT_NEAR(at(mean, 0, 1), 0.8f, 1e-6);
  EXPECT_EQ(at(mean, 7, 7), 0.0f);
}

// The floored maximum: a frame of weak boxes keeps their scores over the
// floor, a frame whose maximum passes the floor is divided by it, and a weak
// obstacle next to a strong one keeps its share of the strong one's value.
TEST(ProbabilityMap, FlooredMaximumNormalisesOnlyAboveTheFloor) {
  auto at = [](const cv::Mat& m, int x, int y) { return m.at<float>(y, x); };
  const std::vector<MapBox> weak = {{cv::Rect(0, 0, 4, 4), 0.3f}};
  const cv::Mat w = WeightDecayedMap(weak, cv::Size(8, 8), MapNormalisation::kFlooredMaximum, nullptr, 1.5f);
  EXPECT_NEAR(at(w, 1, 1), 0.3f / 1.5f, 1e-6);
  EXPECT_NEAR(at(WeightDecayedMap(weak, cv::Size(8, 8), MapNormalisation::kFlooredMaximum, nullptr, 0.2f), 1, 1),
              1.0f, 1e-6);  // 0.3 > the floor 0.2: divided by its maximum
  // Three boxes piled on one obstacle (0.9 + 0.8 / 2 + 0.7 / 3 = 1.533) and
  // a lone box of 0.3 on another: the pile is divided by its maximum.
  const std::vector<MapBox> two = {{cv::Rect(0, 0, 4, 4), 0.9f},
                                   {cv::Rect(0, 0, 4, 4), 0.8f},
                                   {cv::Rect(0, 0, 4, 4), 0.7f},
                                   {cv::Rect(10, 0, 4, 4), 0.3f}};
  const float pile = 0.9f + 0.8f / 2 + 0.7f / 3;
  const cv::Mat f = WeightDecayedMap(two, cv::Size(16, 8), MapNormalisation::kFlooredMaximum, nullptr, 1.5f);
  EXPECT_NEAR(at(f, 1, 1), 1.0f, 1e-6);
  EXPECT_NEAR(at(f, 11, 1), 0.3f / pile, 1e-6);
  EXPECT_EQ(at(f, 7, 7), 0.0f);
  EXPECT_TRUE(cv::countNonZero(WeightDecayedMap({}, cv::Size(4, 3), MapNormalisation::kFlooredMaximum)) == 0);
  EXPECT_THROW(WeightDecayedMap(weak, cv::Size(8, 8), MapNormalisation::kFlooredMaximum, nullptr, 0.0f), Error);
  // The detector's map is the floored one, with the floor of its options.
  MapOptions options;
  options.min_blob_share = 0;
  EXPECT_EQ(options.normalisation, MapNormalisation::kFlooredMaximum);
  EXPECT_NEAR(at(ObstacleMap(weak, cv::Size(8, 8), options), 1, 1), 0.3f / options.normalisation_floor, 1e-6);
}

TEST(ProbabilityMap, OverridesSetTheNormalisation) {
  MapOverrides overrides;
  overrides.normalisation = "paper";
  overrides.normalisation_floor = 2.0;
  std::string why;
  ASSERT_TRUE(overrides.Check(&why)) << why;
  MapOptions options;
  overrides.ApplyTo(&options);
  EXPECT_EQ(options.normalisation, MapNormalisation::kFrameMaximum);
  EXPECT_FLOAT_EQ(options.normalisation_floor, 2.0f);
  overrides.normalisation = "max";
  EXPECT_FALSE(overrides.Check(&why));
  EXPECT_NE(why.find("--map"), std::string::npos);
  overrides.normalisation = "";
  overrides.normalisation_floor = 0;
  EXPECT_FALSE(overrides.Check(&why));
  EXPECT_NE(why.find("--map-floor"), std::string::npos);
  options.normalisation_floor = 0;
  EXPECT_FALSE(options.Check(&why));
}

TEST(ProbabilityMap, ScoreCutAblation) {
  const std::vector<MapBox> boxes = {{cv::Rect(0, 0, 4, 4), 0.2f}, {cv::Rect(10, 0, 4, 4), 0.0f}};
  MapOptions options;
  EXPECT_TRUE(SelectMapBoxes(boxes, options).empty());  // the paper's 0.25 cut
  options.min_score = 0;
  EXPECT_EQ(SelectMapBoxes(boxes, options), (std::vector<size_t>{0}));
}

TEST(ProbabilityMap, VariantNames) {
  for (MapNormalisation n : {MapNormalisation::kFrameMaximum, MapNormalisation::kNone, MapNormalisation::kWeightedMean,
                             MapNormalisation::kFlooredMaximum}) {
    EXPECT_EQ(MapNormalisationFromString(MapNormalisationToString(n)), n);
  }
  EXPECT_THROW(MapNormalisationFromString("max"), UsageError);
}

}  // namespace
}  // namespace org::detect

namespace org::detect {
namespace {

// The command line's map overrides: empty / negative keep the detector's
// defaults, the rest replace them; bad values are named.
TEST(MapOverrides, KeepDefaultsUnlessGivenAndNameBadValues) {
  const MapOptions defaults;
  MapOptions map = defaults;
  MapOverrides none;
  std::string why;
  EXPECT_TRUE(none.Check(&why));
  none.ApplyTo(&map);
  EXPECT_EQ(map.refinement.method, defaults.refinement.method);
  EXPECT_EQ(map.min_blob_share, defaults.min_blob_share);
  EXPECT_EQ(map.refinement.gamma, defaults.refinement.gamma);
  EXPECT_EQ(map.crowd_limit, defaults.crowd_limit);
  MapOverrides negative;
  negative.crowd_limit = -5;  // any negative value keeps the default
  EXPECT_TRUE(negative.Check(&why));
  negative.ApplyTo(&map);
  EXPECT_EQ(map.crowd_limit, defaults.crowd_limit);

  MapOverrides paper;
  paper.refine = "none";
  paper.min_blob = 0;
  paper.refine_gamma = 1.5;
  paper.crowd_limit = 0;
  paper.ApplyTo(&map);
  EXPECT_EQ(map.crowd_limit, 0);
  EXPECT_EQ(map.refinement.method, MapRefinement::kNone);
  EXPECT_EQ(map.min_blob_share, 0.0);
  EXPECT_EQ(map.refinement.gamma, 1.5);

  MapOverrides bad;
  bad.min_blob = 0.2;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("--map-min-blob"), std::string::npos);
  bad.min_blob = -1;
  bad.refine = "sharpen";
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("sharpen"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
