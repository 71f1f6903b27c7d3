#include "detect/box_features.h"

#include <gtest/gtest.h>

namespace org::detect {
namespace {

TEST(BoxFeatures, UniformBoxOnConstructedImage) {
  // 100x50 image: one colour inside the box (20, 10, 40 x 20), another outside.
  cv::Mat bgr(50, 100, CV_8UC3, cv::Scalar(200, 200, 200));
  const cv::Rect box(20, 10, 40, 20);
  bgr(box).setTo(cv::Scalar(30, 60, 90));
  cv::Mat ucm(50, 100, CV_32F, cv::Scalar(0));
  ucm.at<float>(15, 30) = 0.7f;
  ucm.at<float>(16, 30) = 0.7f;
  ucm.at<float>(20, 40) = 0.3f;
  ucm.at<float>(5, 5) = 0.9f;  // outside the box
  const BoxFeatureExtractor extractor(bgr, ucm);
  const BoxFeatureVector f = extractor.Appearance(box, 0.42f);
  EXPECT_FLOAT_EQ(f[0], 0.7f);                      // max ucm inside
  EXPECT_NEAR(f[1], 2.0 / 3.0, 1e-6);               // two of three in the top bin
  EXPECT_NEAR(f[3], 1.7 / 800.0, 1e-7);             // mean over the box
  // Centre box: 20 x 10 at (30, 15): holds (30,15), (30,16), (40,20).
  EXPECT_NEAR(f[2], 1.7 / 200.0, 1e-7);
  EXPECT_NEAR(f[4], 800.0 / 5000.0, 1e-7);          // normalised area
  EXPECT_NEAR(f[5], 2.0, 1e-7);                     // aspect ratio w / h
  EXPECT_NEAR(f[6], 0.4, 1e-7);                     // centre x / W
  EXPECT_NEAR(f[7], 0.4, 1e-7);                     // centre y / H
  EXPECT_NEAR(f[8], 0.4, 1e-7);
  EXPECT_NEAR(f[9], 0.4, 1e-7);
  EXPECT_FLOAT_EQ(f[10], 0.42f);
  for (int c = 11; c <= 13; ++c) EXPECT_NEAR(f[c], 0.0, 1e-4) << "colour std " << c;
  // The ring is grey (S = 0, V = 0.78), the box orange-brown: the S and V
  // histograms are disjoint, so the contrast is 1.
  EXPECT_NEAR(f[15], 1.0, 1e-6);
  EXPECT_NEAR(f[16], 1.0, 1e-6);
  EXPECT_EQ(f[17], 0.f);
  EXPECT_EQ(f[18], 0.f);
}

TEST(BoxFeatures, SameColourRingHasNoContrast) {
  cv::Mat bgr(40, 40, CV_8UC3, cv::Scalar(10, 120, 50));
  const cv::Mat ucm(40, 40, CV_32F, cv::Scalar(0));
  const BoxFeatureExtractor extractor(bgr, ucm);
  const BoxFeatureVector f = extractor.Appearance(cv::Rect(10, 10, 10, 10), 0.f);
  for (int c = 14; c <= 16; ++c) EXPECT_NEAR(f[c], 0.0, 1e-6);
  EXPECT_EQ(f[0], 0.f);
  EXPECT_EQ(f[1], 0.f);
  // A box covering the whole image has an empty ring: contrast 1.
  const BoxFeatureVector whole = extractor.Appearance(cv::Rect(0, 0, 40, 40), 0.f);
  EXPECT_EQ(whole[14], 1.f);
}

TEST(BoxFeatures, ColourStdOfTwoHalves) {
  cv::Mat bgr(20, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  bgr(cv::Rect(0, 0, 10, 20)).setTo(cv::Scalar(255, 255, 255));  // V: 1 left, 0 right
  const BoxFeatureExtractor extractor(bgr, cv::Mat(20, 20, CV_32F, cv::Scalar(0)));
  const BoxFeatureVector f = extractor.Appearance(cv::Rect(0, 0, 20, 20), 0.f);
  EXPECT_NEAR(f[13], 0.5, 1e-5);  // std of half 0, half 1
  EXPECT_EQ(ToPixelRect(cv::Rect2f(-3.f, 2.4f, 10.f, 30.f), cv::Size(20, 20)), cv::Rect(0, 2, 7, 18));
}

}  // namespace
}  // namespace org::detect
