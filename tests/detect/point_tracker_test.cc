#include "detect/point_tracker.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace org::detect {
namespace {

// Smooth random texture, and the same shifted by (dx, dy) pixels.
cv::Mat Texture(int seed) {
  cv::Mat noise(160, 240, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::Mat out;
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  noise.convertTo(out, CV_8U);
  return out;
}

cv::Mat Shifted(const cv::Mat& image, float dx, float dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(PointTracker, FollowsAShiftBothWays) {
  const TrackerOptions options;
  const cv::Mat t = Texture(1);
  const cv::Mat s = Shifted(t, 3.f, -2.f);  // a point x of t is at x + (3, -2) in s
  std::vector<cv::Point2f> points;
  for (int y = 40; y < 120; y += 10) {
    for (int x = 40; x < 200; x += 10) points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  }
  const auto tracks = TrackPoints(BuildTrackingImage(t, options), BuildTrackingImage(s, options), points, options);
  ASSERT_EQ(tracks.size(), points.size());
  for (size_t i = 0; i < tracks.size(); ++i) {
    ASSERT_TRUE(tracks[i].ok) << i;
    EXPECT_EQ(tracks[i].x, points[i]);
    EXPECT_NEAR(tracks[i].a.x, points[i].x + 3.f, 0.1f);
    EXPECT_NEAR(tracks[i].a.y, points[i].y - 2.f, 0.1f);
    EXPECT_LT(tracks[i].fb_error, 0.1f);
  }
}

TEST(PointTracker, LostPointsAreFlaggedWithInfiniteError) {
  const TrackerOptions options;
  const cv::Mat t = Texture(2);
  const cv::Mat s = Shifted(t, 1.f, 1.f);
  // A flat image gives LK nothing to track: every point is lost.
  const cv::Mat flat(t.size(), CV_8U, cv::Scalar(128));
  const std::vector<cv::Point2f> points = {{60.f, 60.f}, {120.f, 80.f}, {500.f, 500.f}};
  const auto lost = TrackPoints(BuildTrackingImage(flat, options), BuildTrackingImage(flat, options), points,
                                options);
  for (const TrackedPoint& p : lost) {
    EXPECT_FALSE(p.ok);
    EXPECT_TRUE(std::isinf(p.fb_error));
  }
  // Mixed: the two inside are found, the one far outside is not.
  const auto mixed = TrackPoints(BuildTrackingImage(t, options), BuildTrackingImage(s, options), points, options);
  EXPECT_TRUE(mixed[0].ok);
  EXPECT_TRUE(mixed[1].ok);
  EXPECT_FALSE(mixed[2].ok);
  EXPECT_TRUE(std::isinf(mixed[2].fb_error));
  EXPECT_TRUE(TrackPoints(BuildTrackingImage(t, options), BuildTrackingImage(s, options), {}, options).empty());
}

TEST(PointTracker, SubsampleIndicesIsEvenAndCapped) {
  EXPECT_EQ(SubsampleIndices(5, 0).size(), 5u);
  EXPECT_EQ(SubsampleIndices(5, 10).size(), 5u);
  const auto k = SubsampleIndices(10000, 3000);
  ASSERT_EQ(k.size(), 3000u);
  EXPECT_EQ(k.front(), 0u);
  for (size_t i = 1; i < k.size(); ++i) {
    EXPECT_GT(k[i], k[i - 1]);
    EXPECT_LE(k[i] - k[i - 1], 4u);
  }
  EXPECT_EQ(TrackerOptions{}.max_points, 3000);
}

TEST(PointTracker, OptionsAreChecked) {
  TrackerOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.window = 20;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("window"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
