#include "detect/box_features.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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
  // A box covering the whole image has an empty ring: no contrast (0).
  const BoxFeatureVector whole = extractor.Appearance(cv::Rect(0, 0, 40, 40), 0.f);
  for (int c = 14; c <= 16; ++c) EXPECT_EQ(whole[c], 0.f);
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

namespace org::detect {
namespace {

// The features 0..3 and 11..16 computed pixel by pixel, as the header defines them.
BoxFeatureVector BruteForceAppearance(const cv::Mat& bgr, const cv::Mat& ucm, const cv::Rect& box) {
  static const float edges[11] = {0.01f, 0.0114f, 0.0155f, 0.024f, 0.043f, 0.08f, 0.154f, 0.27f, 0.38f, 0.55f, 1.f};
  BoxFeatureVector f{};
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  const int cw = std::max(1, box.width / 2), ch = std::max(1, box.height / 2);
  const cv::Rect centre(box.x + (box.width - cw) / 2, box.y + (box.height - ch) / 2, cw, ch);
  double sum = 0, centre_sum = 0;
  int levels[10] = {};
  for (int r = box.y; r < box.y + box.height; ++r) {
    for (int c = box.x; c < box.x + box.width; ++c) {
      const float u = ucm.at<float>(r, c);
      f[0] = std::max(f[0], u);
      sum += u;
      if (centre.contains(cv::Point(c, r))) centre_sum += u;
      if (u > edges[0]) {
        int b = 0;
        while (b < 9 && u > edges[b + 1]) ++b;
        ++levels[b];
      }
    }
  }
  int total = 0, best = 0;
  for (int l : levels) total += l, best = std::max(best, l);
  f[1] = total ? static_cast<float>(static_cast<double>(best) / total) : 0.f;
  f[2] = static_cast<float>(centre_sum / centre.area());
  f[3] = static_cast<float>(sum / box.area());
  cv::Mat bgr_f, hsv;
  bgr.convertTo(bgr_f, CV_32F, 1.0 / 255.0);
  cv::cvtColor(bgr_f, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> channels;
  cv::split(hsv, channels);
  channels[0] *= 1.0 / 360.0;  // hue in [0, 1], rounded to float as the extractor does
  const cv::Rect grown =
      cv::Rect(box.x - box.width / 2, box.y - box.height / 2, box.width + 2 * (box.width / 2),
               box.height + 2 * (box.height / 2)) & image;
  for (int k = 0; k < 3; ++k) {
    double s = 0, s2 = 0, hb[16] = {}, hr[16] = {};
    for (int r = grown.y; r < grown.y + grown.height; ++r) {
      for (int c = grown.x; c < grown.x + grown.width; ++c) {
        const float v = channels[k].at<float>(r, c);
        const int bin = std::clamp(static_cast<int>(v * 16), 0, 15);
        if (box.contains(cv::Point(c, r))) {
          s += v, s2 += static_cast<double>(v) * v;
          ++hb[bin];
        } else {
          ++hr[bin];
        }
      }
    }
    const double mean = s / box.area();
    f[11 + k] = static_cast<float>(std::sqrt(std::max(0.0, s2 / box.area() - mean * mean)));
    double dot = 0, nb = 0, nr = 0;
    for (int b = 0; b < 16; ++b) dot += hb[b] * hr[b], nb += hb[b] * hb[b], nr += hr[b] * hr[b];
    f[14 + k] = (nb > 0 && nr > 0) ? static_cast<float>(1.0 - dot / std::sqrt(nb * nr)) : 0.f;
  }
  return f;
}

TEST(BoxFeatures, SameAsBruteForceOnRandomBoxes) {
  // 300 x 260: large enough that boxes and rings exceed 2^16 pixels (the
  // uint16 histogram integrals then sum strips).
  cv::RNG rng(7);
  cv::Mat bgr(260, 300, CV_8UC3);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(bgr, bgr, cv::Size(5, 5), 2.0);  // some spatial structure
  cv::Mat ucm(bgr.size(), CV_32F, cv::Scalar(0));
  for (int k = 0; k < 4000; ++k) ucm.at<float>(rng.uniform(0, ucm.rows), rng.uniform(0, ucm.cols)) = rng.uniform(0.f, 1.f);
  const BoxFeatureExtractor extractor(bgr, ucm);
  for (int k = 0; k < 60; ++k) {
    const int x = rng.uniform(0, bgr.cols - 2), y = rng.uniform(0, bgr.rows - 2);
    const cv::Rect box(x, y, rng.uniform(1, bgr.cols - x + 1), rng.uniform(1, bgr.rows - y + 1));
    const BoxFeatureVector fast = extractor.Appearance(box, 0.f);
    const BoxFeatureVector slow = BruteForceAppearance(bgr, ucm, box);
    for (int i : {0, 1, 2, 3, 11, 12, 13, 14, 15, 16}) {
      EXPECT_NEAR(fast[i], slow[i], 2e-5) << "feature " << i << " of box " << box;
    }
  }
  // A second extractor alive at the same time has buffers of its own.
  cv::Mat other(bgr.size(), CV_8UC3, cv::Scalar(10, 20, 30));
  const BoxFeatureExtractor second(other, ucm);
  const cv::Rect box(10, 10, 200, 200);
  EXPECT_NEAR(extractor.Appearance(box, 0.f)[13], BruteForceAppearance(bgr, ucm, box)[13], 2e-5);
  EXPECT_NEAR(second.Appearance(box, 0.f)[13], 0.0, 1e-5);
}

}  // namespace
}  // namespace org::detect
