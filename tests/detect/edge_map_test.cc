#include "detect/edge_map.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/gradient_edges.h"
#include "tests/support/test_dir.h"

namespace org::detect {
namespace {

constexpr float kPi = static_cast<float>(CV_PI);

// A bright rectangle (columns 40..109, rows 30..79) on a grey, finely textured background.
cv::Mat RectangleOnTexture() {
  cv::Mat image(120, 160, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::NORMAL, cv::Scalar(110, 100, 90), cv::Scalar(6, 6, 6));
  cv::rectangle(image, cv::Rect(40, 30, 70, 50), cv::Scalar(220, 200, 60), cv::FILLED);
  return image;
}

// Pixels within `tolerance` of the rectangle's outline.
bool NearOutline(int x, int y, int tolerance) {
  const bool in_x = x >= 40 - tolerance && x <= 109 + tolerance;
  const bool in_y = y >= 30 - tolerance && y <= 79 + tolerance;
  const bool near_v = std::min(std::abs(x - 40), std::abs(x - 109)) <= tolerance;
  const bool near_h = std::min(std::abs(y - 30), std::abs(y - 79)) <= tolerance;
  return (near_v && in_y) || (near_h && in_x);
}

TEST(EdgeMap, StrengthPeaksOnTheRectangleOutline) {
  const EdgeMap edges = CreateEdgeDetector({})->Detect(RectangleOnTexture());
  ASSERT_EQ(edges.strength.type(), CV_32FC1);
  ASSERT_EQ(edges.orientation.type(), CV_32FC1);
  ASSERT_EQ(edges.strength.size(), cv::Size(160, 120));
  double lo, hi;
  cv::minMaxLoc(edges.strength, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  int outline_hits = 0, outline_total = 0, strong_off = 0, off_total = 0;
  for (int y = 5; y < 115; ++y) {
    for (int x = 5; x < 155; ++x) {
      if (NearOutline(x, y, 0) && x > 41 && x < 108 && y > 31 && y < 78) continue;
      const float s = edges.strength.at<float>(y, x);
      if (NearOutline(x, y, 3)) {
        if (NearOutline(x, y, 0)) {
          ++outline_total;
          // An edge within one pixel of the true outline.
          const cv::Rect window(x - 1, y - 1, 3, 3);
          double m;
          cv::minMaxLoc(edges.strength(window), nullptr, &m);
          if (m > 0.5) ++outline_hits;
        }
      } else {
        ++off_total;
        if (s > 0.3f) ++strong_off;
      }
    }
  }
  EXPECT_GT(outline_hits, 0.95 * outline_total);
  EXPECT_LT(strong_off, 0.002 * off_total);
}

TEST(EdgeMap, OrientationIsTheNormal) {
  const EdgeMap edges = CreateEdgeDetector({})->Detect(RectangleOnTexture());
  auto angle_gap = [](float a, float b) {
    const float d = std::fabs(a - b);
    return std::min(d, kPi - d);
  };
  // Left and right sides (vertical edges): horizontal normal, 0.
  for (int y = 40; y < 70; y += 5) {
    for (int x : {40, 109}) {
      cv::Point best(x, y);
      for (int dx = -1; dx <= 1; ++dx) {
        if (edges.strength.at<float>(y, x + dx) > edges.strength.at<float>(best)) best = cv::Point(x + dx, y);
      }
      EXPECT_LT(angle_gap(edges.orientation.at<float>(best), 0.f), 0.15f) << "at " << best;
    }
  }
  // Top and bottom sides (horizontal edges): vertical normal, pi/2.
  for (int x = 50; x < 100; x += 7) {
    for (int y : {30, 79}) {
      cv::Point best(x, y);
      for (int dy = -1; dy <= 1; ++dy) {
        if (edges.strength.at<float>(y + dy, x) > edges.strength.at<float>(best)) best = cv::Point(x, y + dy);
      }
      EXPECT_LT(angle_gap(edges.orientation.at<float>(best), kPi / 2), 0.15f) << "at " << best;
    }
  }
}

TEST(EdgeMap, EdgesAreThin) {
  const EdgeMap edges = CreateEdgeDetector({})->Detect(RectangleOnTexture());
  // Across each side, at most one strong pixel in a 7-pixel window.
  for (int y = 40; y < 70; ++y) {
    for (int x : {40, 109}) {
      const cv::Mat across = edges.strength(cv::Rect(x - 3, y, 7, 1)) > 0.3;
      EXPECT_EQ(cv::countNonZero(across), 1) << "row " << y << " column " << x;
    }
  }
  for (int x = 50; x < 100; ++x) {
    for (int y : {30, 79}) {
      const cv::Mat across = edges.strength(cv::Rect(x, y - 3, 1, 7)) > 0.3;
      EXPECT_EQ(cv::countNonZero(across), 1) << "row " << y << " column " << x;
    }
  }
}

TEST(EdgeMap, OrientationOfADiagonalLine) {
  cv::Mat strength(64, 64, CV_32F, cv::Scalar(0));
  for (int i = 0; i < 64; ++i) strength.at<float>(i, i) = 1.f;  // runs along (1, 1)
  const cv::Mat o = ComputeEdgeOrientation(strength);
  EXPECT_NEAR(o.at<float>(32, 32), 3 * kPi / 4, 0.05);  // normal (1, -1)
}

TEST(EdgeMap, FragmentVariantKeepsValuesInRange) {
  EdgeOptions options;
  options.gradient.aggregation = EdgeAggregation::kFragments;
  const EdgeMap edges = CreateEdgeDetector(options)->Detect(RectangleOnTexture());
  double lo, hi;
  cv::minMaxLoc(edges.strength, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_GT(hi, 0.5);
}

TEST(EdgeMap, SkippingWeakPixelsChangesNothing) {
  // Detect() computes the normal, the NMS test and the orientation only
  // where they can matter; the result must equal the plain pipeline's.
  cv::Mat image = RectangleOnTexture();
  cv::circle(image, cv::Point(120, 90), 25, cv::Scalar(40, 60, 200), 3);
  cv::line(image, cv::Point(5, 110), cv::Point(150, 5), cv::Scalar(250, 250, 250), 1);
  for (bool along_gradient : {true, false}) {
    GradientEdgeOptions options;
    options.nms_along_gradient = along_gradient;
    const GradientEdgeDetector detector(options);
    const EdgeMap edges = detector.Detect(image);
    cv::Mat normal;
    const cv::Mat dense = detector.DenseStrength(image, &normal);
    const cv::Mat orientation = ComputeEdgeOrientation(dense);
    cv::Mat strength = SuppressNonMaxima(dense, along_gradient ? normal : orientation, options.nms_radius,
                                         static_cast<float>(options.nms_margin));
    strength.row(0).setTo(0);
    strength.row(strength.rows - 1).setTo(0);
    strength.col(0).setTo(0);
    strength.col(strength.cols - 1).setTo(0);
    cv::threshold(strength, strength, options.min_strength, 0.0, cv::THRESH_TOZERO);
    int edge_pixels = 0;
    for (int y = 0; y < strength.rows; ++y) {
      for (int x = 0; x < strength.cols; ++x) {
        ASSERT_EQ(edges.strength.at<float>(y, x), strength.at<float>(y, x)) << x << "," << y;
        if (strength.at<float>(y, x) > 0.f) {
          ++edge_pixels;
          ASSERT_EQ(edges.orientation.at<float>(y, x), orientation.at<float>(y, x)) << x << "," << y;
        }
      }
    }
    EXPECT_GT(edge_pixels, 300);
  }
}

TEST(EdgeMap, OptionsAreChecked) {
  EdgeOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.gradient.sigmas.clear();
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("sigmas"), std::string::npos);
  EXPECT_THROW(CreateEdgeDetector(options), UsageError);
  EdgeOptions forest;
  forest.method = EdgeMethod::kStructuredForest;
  EXPECT_FALSE(forest.Check(&why));
  EXPECT_NE(why.find("model"), std::string::npos);
}

TEST(EdgeMap, StructuredForestErrorsNameTheModelFile) {
  EdgeOptions options;
  options.method = EdgeMethod::kStructuredForest;
  options.model_path = "/nonexistent/dir/model.yml.gz";
  try {
    CreateEdgeDetector(options);
    FAIL() << "expected org::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/model.yml.gz"), std::string::npos) << e.what();
  }
  testing::TestDir dir;
  const std::string bad = (dir / "model.yml").string();
  std::ofstream(bad) << "%YAML:1.0\nnot_a_model: 1\n";
  options.model_path = bad;
  try {
    CreateEdgeDetector(options);
    FAIL() << "expected org::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
}

TEST(EdgeMap, RejectsWrongImageType) {
  EXPECT_THROW(CreateEdgeDetector({})->Detect(cv::Mat(20, 20, CV_8UC1, cv::Scalar(0))), Error);
}

}  // namespace
}  // namespace org::detect
