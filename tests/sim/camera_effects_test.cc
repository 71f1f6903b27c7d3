// Camera effects on small constructed images: each does what its formula
// says, and nothing at its neutral value.

#include "sim/camera_effects.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace org::sim {
namespace {

cv::Mat Flat(int w, int h, float v) { return cv::Mat(h, w, CV_32FC3, cv::Scalar(v, v, v)); }

TEST(Defocus, DiscKernelIsNormalisedRoundAndFlatInside) {
  const cv::Mat k = DiscKernel(2.0);
  ASSERT_EQ(k.rows, 5);
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-6);
  EXPECT_FLOAT_EQ(k.at<float>(2, 2), k.at<float>(2, 1));        // inside: flat
  EXPECT_LT(k.at<float>(0, 0), 0.25f * k.at<float>(2, 2));       // corner: mostly outside
  EXPECT_FLOAT_EQ(k.at<float>(0, 2), k.at<float>(2, 0));         // round
  // A disc smaller than a pixel: all weight in the centre.
  for (const double r : {0.01, 0.3, 0.5}) {
    const cv::Mat small = DiscKernel(r);
    EXPECT_FLOAT_EQ(small.at<float>(1, 1), 1.0f) << r;
    EXPECT_NEAR(cv::sum(small)[0], 1.0, 1e-6) << r;
  }
}

TEST(Defocus, SpreadsAPointOverTheDisc) {
  cv::Mat img = Flat(15, 15, 0.0f);
  img.at<cv::Vec3f>(7, 7) = cv::Vec3f(1, 1, 1);
  ApplyDefocus(3.0, &img);
  EXPECT_NEAR(cv::sum(img)[0], 1.0, 1e-5);  // energy kept
  EXPECT_GT(img.at<cv::Vec3f>(7, 9)[0], 0.0f);
  EXPECT_EQ(img.at<cv::Vec3f>(7, 11)[0], 0.0f);  // 4 px away: outside the disc
  EXPECT_NEAR(img.at<cv::Vec3f>(7, 8)[0], img.at<cv::Vec3f>(8, 7)[0], 1e-7);
  cv::Mat same = Flat(4, 4, 0.5f);
  ApplyDefocus(0.0, &same);
  EXPECT_EQ(cv::norm(same, Flat(4, 4, 0.5f), cv::NORM_INF), 0.0);
}

TEST(Vignetting, DarkensTheFarthestCornerByTheSetFactor) {
  cv::Mat img = Flat(21, 11, 0.8f);
  const Eigen::Vector2d centre(10, 5);
  ApplyVignetting(0.3, centre, &img);
  EXPECT_NEAR(img.at<cv::Vec3f>(5, 10)[1], 0.8f, 1e-6);         // centre untouched
  EXPECT_NEAR(img.at<cv::Vec3f>(0, 0)[1], 0.8f * 0.7f, 1e-6);   // corner: 1 - 0.3
  EXPECT_NEAR(img.at<cv::Vec3f>(10, 20)[1], 0.8f * 0.7f, 1e-6);
  // Half way along the diagonal: 1 - 0.3 / 4.
  EXPECT_NEAR(VignettingGain(Eigen::Vector2d(5, 2.5), centre, FarthestCornerDistance(centre, 21, 11), 0.3),
              1.0 - 0.075, 1e-6);
  // Off-centre principal point: the farthest corner gets 1 - v, the nearest less darkening.
  cv::Mat off = Flat(21, 11, 1.0f);
  ApplyVignetting(0.5, Eigen::Vector2d(4, 3), &off);
  EXPECT_NEAR(off.at<cv::Vec3f>(10, 20)[0], 0.5f, 1e-6);
  EXPECT_GT(off.at<cv::Vec3f>(0, 0)[0], 0.9f);
}

TEST(WhiteBalance, ScalesEachChannel) {
  cv::Mat img = Flat(3, 2, 0.5f);
  ApplyWhiteBalance(Eigen::Vector3f(1.2f, 1.0f, 0.8f), &img);
  const cv::Vec3f p = img.at<cv::Vec3f>(1, 2);
  EXPECT_FLOAT_EQ(p[0], 0.6f);
  EXPECT_FLOAT_EQ(p[1], 0.5f);
  EXPECT_FLOAT_EQ(p[2], 0.4f);
}

TEST(ShotNoise, VarianceGrowsWithTheSignal) {
  // Three brightness bands; the variance of each is k x its level.
  const double k = 1e-3;
  cv::Mat img(300, 100, CV_32FC3);
  const float levels[3] = {0.02f, 0.2f, 0.8f};
  for (int band = 0; band < 3; ++band) img.rowRange(100 * band, 100 * band + 100).setTo(cv::Scalar::all(levels[band]));
  cv::Mat noisy = img.clone();
  AddShotNoise(k, 42, &noisy);
  for (int band = 0; band < 3; ++band) {
    cv::Scalar mean, sd;
    cv::meanStdDev(noisy.rowRange(100 * band, 100 * band + 100).reshape(1), mean, sd);
    EXPECT_NEAR(mean[0], levels[band], 4 * std::sqrt(k * levels[band] / 30000));
    EXPECT_NEAR(sd[0] * sd[0] / (k * levels[band]), 1.0, 0.05) << "band " << band;
  }
  // Deterministic from the seed, and black stays black.
  cv::Mat again = img.clone();
  AddShotNoise(k, 42, &again);
  EXPECT_EQ(cv::norm(noisy, again, cv::NORM_INF), 0.0);
  cv::Mat black = Flat(8, 8, 0.0f);
  AddShotNoise(k, 42, &black);
  EXPECT_EQ(cv::countNonZero(black.reshape(1)), 0);
}

TEST(Jpeg, RoundTripChangesPixelsButKeepsSizeAndType) {
  cv::Mat img(48, 64, CV_8UC3);
  cv::randu(img, 0, 255);
  const cv::Mat low = JpegRoundTrip(img, 30), high = JpegRoundTrip(img, 95);
  EXPECT_EQ(low.size(), img.size());
  EXPECT_EQ(low.type(), img.type());
  EXPECT_GT(cv::norm(low, img, cv::NORM_L1), 0.0);
  EXPECT_LT(cv::norm(high, img, cv::NORM_L2), cv::norm(low, img, cv::NORM_L2));  // lower quality, larger error
  EXPECT_THROW(JpegRoundTrip(img, 0), Error);
}

TEST(CameraEffects, NeutralValuesLeaveTheImageAlone) {
  cv::Mat img(5, 7, CV_32FC3);
  cv::randu(img, 0.0, 1.0);
  const cv::Mat before = img.clone();
  ApplyDefocus(0, &img);
  ApplyVignetting(0, Eigen::Vector2d(3, 2), &img);
  ApplyWhiteBalance(Eigen::Vector3f::Ones(), &img);
  AddShotNoise(0, 1, &img);
  EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace org::sim
