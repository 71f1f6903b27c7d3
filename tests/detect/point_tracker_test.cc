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

// A motion beyond what the pyramid recovers (25 px with one level above the
// base) is found when the search starts near it (the floor homography's
// prediction, TrackerOptions::start_at_floor_prediction), and not from x.
TEST(PointTracker, StartingAtAPredictionRecoversALargeMotion) {
  TrackerOptions options;
  options.max_level = 1;
  const cv::Mat t = Texture(3);
  const cv::Mat s = Shifted(t, 25.f, -8.f);
  std::vector<cv::Point2f> points, starts;
  for (int y = 40; y < 120; y += 10) {
    for (int x = 40; x < 180; x += 10) {
      points.emplace_back(static_cast<float>(x), static_cast<float>(y));
      starts.emplace_back(x + 23.5f, y - 7.f);  // the prediction, 1-2 px off
    }
  }
  const TrackingImage image_t = BuildTrackingImage(t, options), image_s = BuildTrackingImage(s, options);
  const auto accurate = [&](const std::vector<TrackedPoint>& tracks) {
    int n = 0;
    for (size_t i = 0; i < tracks.size(); ++i) {
      n += tracks[i].ok && std::abs(tracks[i].a.x - points[i].x - 25.f) < 0.2f &&
           std::abs(tracks[i].a.y - points[i].y + 8.f) < 0.2f && tracks[i].fb_error < 0.2f;
    }
    return n;
  };
  const int from_x = accurate(TrackPoints(image_t, image_s, points, options));
  const int from_start = accurate(TrackPoints(image_t, image_s, points, options, &starts));
  EXPECT_EQ(from_start, static_cast<int>(points.size()));
  EXPECT_LT(from_x, static_cast<int>(points.size()) / 2);
  // The same through the scaled entry point (equal sizes: TrackPoints itself).
  EXPECT_EQ(accurate(TrackPointsAtScale(image_t, image_s, points, t.size(), options, &starts)), from_start);
}

// A start that is far off (the floor prediction of a point on an obstacle:
// its parallax) loses the point or finds a wrong match; with
// retry_from_x_fb_px such a point is tracked again from x, where the true
// small motion is found; points whose start was good keep their track.
TEST(PointTracker, RetryFromXRecoversPointsWithABadStart) {
  TrackerOptions options;
  options.max_level = 1;
  const cv::Mat t = Texture(4);
  const cv::Mat s = Shifted(t, 2.f, 1.f);
  std::vector<cv::Point2f> points, starts;
  for (int y = 40; y < 120; y += 10) {
    for (int x = 40; x < 180; x += 10) {
      points.emplace_back(static_cast<float>(x), static_cast<float>(y));
      const bool bad = (x / 10) % 2 == 0;  // every other column starts 30 px off
      starts.emplace_back(x + (bad ? 32.f : 2.3f), y + (bad ? -29.f : 1.2f));
    }
  }
  const TrackingImage image_t = BuildTrackingImage(t, options), image_s = BuildTrackingImage(s, options);
  const auto accurate = [&](const std::vector<TrackedPoint>& tracks) {
    int n = 0;
    for (size_t i = 0; i < tracks.size(); ++i) {
      n += tracks[i].ok && std::abs(tracks[i].a.x - points[i].x - 2.f) < 0.2f &&
           std::abs(tracks[i].a.y - points[i].y - 1.f) < 0.2f && tracks[i].fb_error < 0.2f;
    }
    return n;
  };
  const int n = static_cast<int>(points.size());
  const int without = accurate(TrackPoints(image_t, image_s, points, options, &starts));
  EXPECT_LE(without, n * 3 / 4);  // the bad starts' points are lost or wrong
  EXPECT_GE(without, n / 2 - 1);  // the good starts' are right
  options.retry_from_x_fb_px = 1.f;
  // A few bad starts lock onto a wrong match that is consistent both ways
  // (fb error under 1 px on this smooth texture): no retry can tell.
  const int with = accurate(TrackPoints(image_t, image_s, points, options, &starts));
  EXPECT_GE(with, n * 85 / 100);
  EXPECT_GE(with, without + n / 4);
  TrackerOptions bad;
  bad.retry_from_x_fb_px = -1.f;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("retry_from_x_fb_px"), std::string::npos);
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

// A sharp texture at 4x the working size, shifted there by 4 * shift_x
// working px, and both frames downsized (INTER_AREA) to `factor` times the
// working size: the pair a camera at that resolution would see.
struct ScaledPair {
  TrackingImage t, s;
};
ScaledPair ShiftedPairAt(cv::Size work, float shift_x, int factor, const TrackerOptions& options) {
  cv::Mat noise(4 * work.height, 4 * work.width, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat fine_t;
  noise.convertTo(fine_t, CV_8U);
  const cv::Mat fine_s = Shifted(fine_t, 4 * shift_x, 0.f);
  const cv::Size size(factor * work.width, factor * work.height);
  cv::Mat t, s;
  cv::resize(fine_t, t, size, 0, 0, cv::INTER_AREA);
  cv::resize(fine_s, s, size, 0, 0, cv::INTER_AREA);
  return {BuildTrackingImage(t, options), BuildTrackingImage(s, options)};
}

// Mean |recovered - true shift| in working px of a grid of working points.
double MeanShiftError(const std::vector<TrackedPoint>& tracks, float shift_x) {
  double sum = 0;
  for (const TrackedPoint& p : tracks) {
    EXPECT_TRUE(p.ok);
    sum += std::hypot(p.a.x - p.x.x - shift_x, p.a.y - p.x.y);
  }
  return sum / tracks.size();
}

TEST(PointTracker, FinerTrackingRecoversASubPixelShiftBetterInWorkingPixels) {
  const TrackerOptions options;
  const cv::Size work(160, 120);
  const float shift = 0.3f;  // working px: 0.6 px at 2x
  std::vector<cv::Point2f> points;
  for (int y = 30; y <= 90; y += 6) {
    for (int x = 30; x <= 130; x += 6) points.emplace_back(static_cast<float>(x), static_cast<float>(y));
  }
  const ScaledPair at1 = ShiftedPairAt(work, shift, 1, options);
  const ScaledPair at2 = ShiftedPairAt(work, shift, 2, options);
  ASSERT_EQ(at2.t.size, cv::Size(320, 240));
  const auto coarse = TrackPointsAtScale(at1.t, at1.s, points, work, options);
  const auto fine = TrackPointsAtScale(at2.t, at2.s, points, work, options);
  ASSERT_EQ(fine.size(), points.size());
  for (size_t i = 0; i < fine.size(); ++i) {
    EXPECT_EQ(fine[i].x, points[i]);  // the working point itself, not its tracking-size image
    EXPECT_NEAR(fine[i].a.x, points[i].x + shift, 0.1f) << i;  // a in working px
    EXPECT_NEAR(fine[i].a.y, points[i].y, 0.1f) << i;
  }
  // Measured: 0.030 px at 1x, 0.004 px at 2x.
  const double coarse_error = MeanShiftError(coarse, shift), fine_error = MeanShiftError(fine, shift);
  EXPECT_LT(fine_error, 0.6 * coarse_error) << "1x: " << coarse_error << " px, 2x: " << fine_error << " px";
}

TEST(PointTracker, ScaledTrackingGivesFbErrorsInThePointsPixels) {
  const TrackerOptions options;
  const cv::Mat t = Texture(3);
  const cv::Mat s = Shifted(t, 1.3f, 0.4f);
  const TrackingImage image_t = BuildTrackingImage(t, options), image_s = BuildTrackingImage(s, options);
  // Points given at half the images' size (s = 2): the same tracks as
  // TrackPoints at 2 u + 0.5, with a and fb halved.
  const cv::Size half(t.cols / 2, t.rows / 2);
  std::vector<cv::Point2f> points, doubled;
  for (int y = 20; y < 60; y += 7) {
    for (int x = 20; x < 100; x += 7) {
      points.emplace_back(x + 0.25f, y);
      doubled.emplace_back(2 * (x + 0.25f) + 0.5f, 2 * y + 0.5f);
    }
  }
  const auto scaled = TrackPointsAtScale(image_t, image_s, points, half, options);
  const auto direct = TrackPoints(image_t, image_s, doubled, options);
  ASSERT_EQ(scaled.size(), direct.size());
  for (size_t i = 0; i < scaled.size(); ++i) {
    ASSERT_TRUE(direct[i].ok) << i;
    ASSERT_TRUE(scaled[i].ok) << i;
    EXPECT_EQ(scaled[i].x, points[i]);
    EXPECT_FLOAT_EQ(scaled[i].a.x, (direct[i].a.x + 0.5f) / 2 - 0.5f);
    EXPECT_FLOAT_EQ(scaled[i].a.y, (direct[i].a.y + 0.5f) / 2 - 0.5f);
    EXPECT_FLOAT_EQ(scaled[i].fb_error, direct[i].fb_error / 2);
  }
  // Same size: TrackPoints itself.
  const auto same = TrackPointsAtScale(image_t, image_s, doubled, t.size(), options);
  for (size_t i = 0; i < same.size(); ++i) EXPECT_EQ(same[i].a, direct[i].a);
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
