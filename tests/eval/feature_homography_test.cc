#include "eval/feature_homography.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/ground_homography.h"
#include "sim/sim_sequence.h"

namespace org::eval {
namespace {

// A textured plane: blobs and lines of random colours on smoothed noise.
cv::Mat TexturedPlane(cv::Size size, uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat noise(size, CV_8UC3);
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1), r(3, 25), c(0, 255);
  for (int i = 0; i < 250; ++i) {
    cv::circle(noise, {x(rng), y(rng)}, r(rng), cv::Scalar(c(rng), c(rng), c(rng)), cv::FILLED, cv::LINE_AA);
    cv::line(noise, {x(rng), y(rng)}, {x(rng), y(rng)}, cv::Scalar(c(rng), c(rng), c(rng)), 2, cv::LINE_AA);
  }
  return noise;
}

Eigen::Matrix3d KnownH() {
  Eigen::Matrix3d H;
  H << 0.98, -0.03, 12.0,   //
      0.02, 0.95, 25.0,     //
      1e-5, -6e-5, 1.0;
  return H;
}

TEST(FeatureHomography, RecoversAKnownHomographySubPixel) {
  const cv::Mat t = TexturedPlane({640, 480}, 3);
  const Eigen::Matrix3d H = KnownH();
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::Mat s;
  cv::warpPerspective(t, s, Hcv, t.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);  // s(H x) = t(x)
  FeatureHomographyOptions options;
  options.lower_fraction = 1.0;
  const FeatureHomographyResult result = EstimateHomographyFromFeatures(t, s, options);
  ASSERT_TRUE(result.ok) << result.failure;
  EXPECT_GT(result.inliers, 100);
  // Where the warp stays inside the image (borders are reflected, not the plane).
  cv::Mat region = cv::Mat::zeros(t.size(), CV_8U);
  region(cv::Rect(40, 40, 520, 380)).setTo(255);
  EXPECT_LT(HomographyDiscrepancy(result.H, H, t.size(), region), 0.5);
  EXPECT_GT(HomographyDiscrepancy(Eigen::Matrix3d::Identity(), H, t.size(), region), 10.0);
}

TEST(FeatureHomography, OrbAlsoWorks) {
  const cv::Mat t = TexturedPlane({640, 480}, 5);
  const Eigen::Matrix3d H = KnownH();
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::Mat s;
  cv::warpPerspective(t, s, Hcv, t.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  FeatureHomographyOptions options;
  options.features = FeatureType::kOrb;
  options.lower_fraction = 1.0;
  const FeatureHomographyResult result = EstimateHomographyFromFeatures(t, s, options);
  ASSERT_TRUE(result.ok) << result.failure;
  cv::Mat region = cv::Mat::zeros(t.size(), CV_8U);
  region(cv::Rect(40, 40, 520, 380)).setTo(255);
  EXPECT_LT(HomographyDiscrepancy(result.H, H, t.size(), region), 1.5);
}

TEST(FeatureHomography, TexturelessFloorIsAClearFailure) {
  const cv::Mat flat(480, 640, CV_8UC3, cv::Scalar(120, 130, 140));
  const FeatureHomographyResult result = EstimateHomographyFromFeatures(flat, flat);
  EXPECT_FALSE(result.ok);
  EXPECT_FALSE(result.failure.empty());
}

TEST(FeatureHomography, FloorRegionBelowTheHorizon) {
  CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 500;
  camera.cx = 320;
  camera.cy = 240;
  GroundPlane ground;  // camera looking straight ahead, 0.5 m above the floor
  ground.normal = Eigen::Vector3d(0, -1, 0);
  ground.distance = 0.5;
  FeatureHomographyOptions options;
  options.max_floor_distance_m = 5.0;
  const cv::Mat mask = FloorRegionMask({640, 480}, options, &camera, &ground);
  EXPECT_EQ(mask.at<uint8_t>(100, 320), 0);    // above the horizon
  EXPECT_EQ(mask.at<uint8_t>(250, 320), 0);    // floor, but farther than 5 m
  EXPECT_EQ(mask.at<uint8_t>(400, 320), 255);  // near floor
  FeatureHomographyOptions bad;
  bad.ratio = 1.5;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_THROW(EstimateHomographyFromFeatures(mask, mask, bad), UsageError);
}

// A rendered pair on a strongly reflective floor (sim/): the feature-matched
// H is compared with the exact odometry H. Only that it runs and returns a
// valid H or a clear failure is asserted; the error is reported (the
// accuracy report measures its effect on detection).
TEST(FeatureHomography, ReflectiveFloorPairFromTheSimulator) {
  sim::SimSequenceSpec spec;
  spec.width = 480;
  spec.height = 270;
  spec.frames = 4;
  spec.step = 0.08;
  spec.floor = sim::FloorFamily::kMarble;
  spec.reflection_strength = 0.75;
  spec.obstacles = {sim::ObstacleType::kBox, sim::ObstacleType::kBottle};
  spec.obstacle_distance = 1.5;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  const CalibrationBundle& calib = seq.calibration;
  const size_t t = 3, s = 0;
  const FeatureHomographyResult result =
      EstimateHomographyFromFeatures(seq.images[t], seq.images[s], {}, &calib.camera, &calib.ground);
  const Eigen::Matrix3d truth = GroundHomographyFromOdometry(calib.camera.K(), seq.odom_from_base[t],
                                                             seq.odom_from_base[s], calib.base_from_camera, calib.ground);
  const cv::Mat region = FloorRegionMask(seq.images[t].size(), {}, &calib.camera, &calib.ground);
  EXPECT_GT(cv::countNonZero(region), 0);
  if (result.ok) {
    EXPECT_TRUE(result.H.allFinite());
    EXPECT_GE(result.inliers, FeatureHomographyOptions{}.min_inliers);
    const double error = HomographyDiscrepancy(result.H, truth, seq.images[t].size(), region);
    std::printf("reflective floor: %d matches, %d inliers, mean error vs odometry H %.2f px\n", result.matches,
                result.inliers, error);
    RecordProperty("discrepancy_px", std::to_string(error));
  } else {
    EXPECT_FALSE(result.failure.empty());
    std::printf("reflective floor: feature homography failed: %s\n", result.failure.c_str());
  }
  // The true H moves the floor: the identity is far from it.
  EXPECT_GT(HomographyDiscrepancy(Eigen::Matrix3d::Identity(), truth, seq.images[t].size(), region), 2.0);
}

}  // namespace
}  // namespace org::eval
