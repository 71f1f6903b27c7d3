#include "detect/map_refinement.h"

#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/probability_map.h"

namespace org::detect {
namespace {

// A 120 x 80 floor of grey noise (two grey levels, like tiles) with a red
// 20 x 20 obstacle at (50, 30); a box twice the obstacle's size around it.
struct FloorWithObstacle {
  cv::Mat bgr = cv::Mat(80, 120, CV_8UC3);
  const cv::Rect obstacle{50, 30, 20, 20};
  const cv::Rect box{40, 20, 40, 40};  // 4x the obstacle's area: 3/4 of it floor
  FloorWithObstacle() {
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> grey(0, 1);
    for (int y = 0; y < bgr.rows; ++y) {
      for (int x = 0; x < bgr.cols; ++x) {
        const uchar v = grey(rng) ? 120 : 160;
        bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
      }
    }
    bgr(obstacle).setTo(cv::Scalar(30, 40, 200));
  }
};

// Unsmoothed unless asked: the exact per-bin weights.
MapRefinementOptions Colour(double smoothing = 0, bool single_region = true) {
  MapRefinementOptions o;
  o.method = MapRefinement::kColour;
  o.smoothing = smoothing;
  o.single_region = single_region;
  o.min_weight = 0.1;
  return o;
}

int Blobs(const cv::Mat& mask) {
  cv::Mat components;
  return cv::connectedComponents(mask, components, 8) - 1;
}

TEST(MapRefinement, ObstaclePixelsKeepTheirWeightFloorPixelsLoseIt) {
  const FloorWithObstacle scene;
  const BoxColourContrast contrast(scene.bgr, Colour());
  const cv::Mat w = contrast.Weights(scene.box);
  ASSERT_EQ(w.size(), scene.box.size());
  ASSERT_EQ(w.type(), CV_32F);
  const cv::Rect inner = scene.obstacle - scene.box.tl();
  EXPECT_NEAR(cv::mean(w(inner))[0], 1.0, 1e-6);  // its colour is only inside
  // Floor inside the box: share phi = 3/4 of the box, so P = phi / (phi + 1)
  // = 3/7 and w = P^2 (about 0.18, noise aside); well below the obstacle's.
  double floor_max = 0;
  for (int y = 0; y < w.rows; ++y) {
    for (int x = 0; x < w.cols; ++x) {
      if (!inner.contains({x, y})) floor_max = std::max(floor_max, static_cast<double>(w.at<float>(y, x)));
    }
  }
  EXPECT_LT(floor_max, 0.3);
  EXPECT_GE(floor_max, Colour().min_weight);
}

TEST(MapRefinement, BoxWithoutSurroundAndBoxesOutsideTheImage) {
  const FloorWithObstacle scene;
  const BoxColourContrast contrast(scene.bgr, Colour());
  const cv::Mat whole = contrast.Weights(cv::Rect(0, 0, 120, 80));
  EXPECT_EQ(cv::countNonZero(whole != 1.0f), 0);  // nothing to contrast with: weight 1
  EXPECT_TRUE(contrast.Weights(cv::Rect(200, 200, 10, 10)).empty());
  EXPECT_EQ(contrast.Weights(cv::Rect(110, 70, 30, 30)).size(), cv::Size(10, 10));  // clipped
}

// The refined map puts the obstacle above every floor pixel of its box; the
// paper's map paints the box flat, so no threshold separates them.
TEST(MapRefinement, RefinedMapSeparatesTheObstacleFromTheFloorInItsBox) {
  const FloorWithObstacle scene;
  const std::vector<MapBox> kept = {{scene.box, 0.8f}};
  const cv::Mat paper = WeightDecayedMap(kept, scene.bgr.size());
  EXPECT_EQ(cv::countNonZero(paper > 0.5f), scene.box.area());
  const BoxColourContrast contrast(scene.bgr, Colour());
  const std::vector<cv::Mat> weights = {contrast.Weights(scene.box)};
  const cv::Mat refined = WeightDecayedMap(kept, scene.bgr.size(), MapNormalisation::kFrameMaximum, &weights);
  const cv::Mat above = refined > 0.5f;
  EXPECT_EQ(cv::countNonZero(above), scene.obstacle.area());
  EXPECT_EQ(cv::countNonZero(above(scene.obstacle)), scene.obstacle.area());
  // Unnormalised, a pixel gets the box's score times its weight.
  const cv::Mat raw = WeightDecayedMap(kept, scene.bgr.size(), MapNormalisation::kNone, &weights);
  EXPECT_NEAR(raw.at<float>(40, 60), 0.8f, 1e-6);
  EXPECT_NEAR(raw.at<float>(21, 41), 0.8f * weights[0].at<float>(1, 1), 1e-6);
}

TEST(MapRefinement, OptionsAndWeightsAreChecked) {
  MapRefinementOptions o = Colour();
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.surround_scale = 1.0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("surround_scale"), std::string::npos);
  o = Colour();
  o.bins = 1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THROW(MapRefinementFromString("grabcut"), UsageError);
  EXPECT_EQ(MapRefinementFromString("colour"), MapRefinement::kColour);
  const std::vector<MapBox> kept = {{cv::Rect(0, 0, 4, 4), 0.5f}};
  const std::vector<cv::Mat> wrong = {cv::Mat(3, 3, CV_32F, cv::Scalar(1))};
  EXPECT_THROW(WeightDecayedMap(kept, cv::Size(10, 10), MapNormalisation::kNone, &wrong), Error);
}

// Sensor noise and stray pixels of the obstacle's colour on the floor: the
// unsmoothed weights fall apart into many blobs at the threshold (each a
// false instance), the smoothed ones give one blob on the obstacle.
TEST(MapRefinement, SmoothingKeepsOneBlobPerObstacle) {
  FloorWithObstacle scene;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coin(0, 19);
  for (int y = scene.box.y; y < scene.box.y + scene.box.height; ++y) {
    for (int x = scene.box.x; x < scene.box.x + scene.box.width; ++x) {
      if (!scene.obstacle.contains({x, y}) && coin(rng) == 0) scene.bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(30, 40, 200);
    }
  }
  const std::vector<MapBox> kept = {{scene.box, 0.8f}};
  auto blobs_of = [&](double smoothing) {
    const BoxColourContrast contrast(scene.bgr, Colour(smoothing, /*single_region=*/false));
    const std::vector<cv::Mat> weights = {contrast.Weights(scene.box)};
    const cv::Mat map = WeightDecayedMap(kept, scene.bgr.size(), MapNormalisation::kFrameMaximum, &weights);
    const cv::Mat above = map > 0.5f;
    EXPECT_GE(cv::countNonZero(above(scene.obstacle)), scene.obstacle.area() * 9 / 10);
    return Blobs(above);
  };
  EXPECT_GT(blobs_of(0), 10);
  EXPECT_EQ(blobs_of(MapRefinementOptions().smoothing), 1);
}

// A box over an obstacle and its mirror image on the floor below (the same
// colours, a little darker, apart by a 7 px floor band at the contact line):
// one box paints one object, so only the obstacle, the stronger region,
// keeps its weights and the mirror image drops to the least weight; with
// every region kept both come out as blobs.
TEST(MapRefinement, OneBoxPaintsOneObjectNotItsMirrorImage) {
  FloorWithObstacle scene;
  const cv::Rect mirror(50, 57, 20, 9);  // shorter: the box cuts it
  scene.bgr(mirror).setTo(cv::Scalar(25, 35, 170));
  const cv::Rect box(40, 20, 40, 46);
  const std::vector<MapBox> kept = {{box, 0.8f}};
  auto map_of = [&](bool single_region) {
    const BoxColourContrast contrast(scene.bgr, Colour(MapRefinementOptions().smoothing, single_region));
    const std::vector<cv::Mat> weights = {contrast.Weights(box)};
    return cv::Mat(WeightDecayedMap(kept, scene.bgr.size(), MapNormalisation::kFrameMaximum, &weights) > 0.5f);
  };
  const cv::Mat one = map_of(true), both = map_of(false);
  EXPECT_EQ(Blobs(one), 1);
  EXPECT_GE(cv::countNonZero(one(scene.obstacle)), scene.obstacle.area() * 9 / 10);
  EXPECT_EQ(cv::countNonZero(one(mirror)), 0);
  EXPECT_EQ(Blobs(both), 2);
  EXPECT_GE(cv::countNonZero(both(mirror)), mirror.area() / 2);
}

// The tight box: a box four times an obstacle's size, with stray obstacle-
// coloured pixels on its floor, paints 1 on the obstacle's own box and the
// least weight elsewhere; one rectangle, so one blob.
TEST(MapRefinement, TightBoxShrinksABoxToItsObstacle) {
  FloorWithObstacle scene;
  scene.bgr.at<cv::Vec3b>(22, 42) = cv::Vec3b(30, 40, 200);  // a stray pixel in a corner
  MapRefinementOptions options = Colour(MapRefinementOptions().smoothing);
  options.method = MapRefinement::kTightBox;
  const BoxColourContrast contrast(scene.bgr, options);
  const cv::Mat w = contrast.Weights(scene.box);
  const cv::Mat one = w == 1.0f;
  const cv::Rect tight = cv::boundingRect(one) + scene.box.tl();
  EXPECT_EQ(cv::countNonZero(one), tight.area());  // a rectangle
  // The obstacle's box, within the smoothing's reach (about 2 px).
  EXPECT_LE(std::abs(tight.x - scene.obstacle.x), 3);
  EXPECT_LE(std::abs(tight.y - scene.obstacle.y), 3);
  EXPECT_LE(std::abs(tight.br().x - scene.obstacle.br().x), 3);
  EXPECT_LE(std::abs(tight.br().y - scene.obstacle.br().y), 3);
  EXPECT_NEAR(w.at<float>(1, 1), options.min_weight, 1e-6);
  // A floor-only box has no colour of its own: it keeps its whole area.
  const cv::Mat floor = contrast.Weights(cv::Rect(2, 2, 30, 30));
  EXPECT_EQ(cv::countNonZero(floor == 1.0f), 30 * 30);
}

}  // namespace
}  // namespace org::detect
