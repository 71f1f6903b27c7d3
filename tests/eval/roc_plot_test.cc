#include "eval/roc_plot.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::eval {
namespace {

RocCurve SyntheticCurve(double sharpness) {
  RocCurve curve;
  for (int i = 0; i <= 200; ++i) {
    const double t = 0.005 * i;
    const double fpr = 0.08 * std::pow(1 - t, 3);
    curve.points.push_back({t, std::pow(fpr / 0.08, 1.0 / sharpness), fpr, 0.8 * (1 - t), 2 * (1 - t)});
  }
  return curve;
}

TEST(RocPlot, NiceTicks) {
  const std::vector<double> unit = NiceTicks(0, 1, 5);
  ASSERT_EQ(unit.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(unit[i], 0.2 * i, 1e-12);
  const std::vector<double> t = NiceTicks(0, 0.084, 6);
  ASSERT_GE(t.size(), 4u);
  EXPECT_NEAR(t[1] - t[0], 0.02, 1e-12);  // 0.014 rounds up to the 1-2-5 step 0.02
}

TEST(RocPlot, DrawsSeveralCurvesAndWritesAPng) {
  org::testing::TestDir dir;
  std::vector<RocSeries> series(2);
  series[0].name = "AGR+AR";
  series[0].curve = SyntheticCurve(3);
  series[0].operating_index = OperatingPointIndex(series[0].curve);
  series[1].name = "reference";
  series[1].curve = SyntheticCurve(1.5);
  series[1].dashed = true;
  const cv::Mat plot = DrawRocPlot(series);
  ASSERT_EQ(plot.size(), cv::Size(1000, 750));
  WriteImageAtomic(dir / "roc.png", plot);
  const cv::Mat back = cv::imread((dir / "roc.png").string());
  ASSERT_FALSE(back.empty());
  // Non-trivial: curve colours are present, not just white and black.
  cv::Mat hsv;
  cv::cvtColor(back, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  EXPECT_GT(cv::countNonZero(ch[1] > 100), 1000);
  // The two curves differ, so drawing only the first changes the image.
  const cv::Mat one = DrawRocPlot({series[0]});
  EXPECT_GT(cv::norm(one, plot, cv::NORM_L1), 1000.0);
}

TEST(RocPlot, RejectsBadOptions) {
  RocPlotOptions options;
  options.width = 10;
  EXPECT_THROW(DrawRocPlot({}, options), UsageError);
  EXPECT_FALSE(DrawRocPlot({}).empty());  // empty plot: axes only
}

}  // namespace
}  // namespace org::eval
