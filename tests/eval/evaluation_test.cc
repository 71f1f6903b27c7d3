#include "eval/evaluation.h"

#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::eval {
namespace {

// 20 x 20 frame, floor everywhere except:
//   A: GT obstacle (label 2), row 2, cols 2..11 (10 px); predicted cols 2..7
//      at 0.8 (6 px, 60%: detected), a 1 x 6 horizontal blob.
//   B: GT obstacle (label 3), col 2, rows 6..15 (10 px); predicted rows 6..9
//      at 0.8 (4 px, 40%: missed), a 4 x 1 vertical blob.
//   F: a false blob on the floor, rows 17..18, cols 10..12 (6 px) at 0.27.
//   U: unlabelled (label 0), rows 10..14, cols 12..17 (30 px), predicted at
//      0.9: ignored by every metric.
struct HandMadeFrame {
  cv::Mat map = cv::Mat::zeros(20, 20, CV_32F);
  cv::Mat label = cv::Mat::ones(20, 20, CV_8U);
  HandMadeFrame() {
    label(cv::Rect(2, 2, 10, 1)).setTo(2);
    map(cv::Rect(2, 2, 6, 1)).setTo(0.8f);
    label(cv::Rect(2, 6, 1, 10)).setTo(3);
    map(cv::Rect(2, 6, 1, 4)).setTo(0.8f);
    map(cv::Rect(10, 17, 3, 2)).setTo(0.27f);
    label(cv::Rect(12, 10, 6, 5)).setTo(0);
    map(cv::Rect(12, 10, 6, 5)).setTo(0.9f);
  }
};

constexpr int kAt025 = 50;  // threshold index of 0.25
constexpr int kAt0275 = 55;  // 0.275: the false blob (0.27) is no longer > t

TEST(Evaluation, HandMadeMasksPaperRule) {
  HandMadeFrame f;
  MetricsAccumulator acc;
  acc.AddFrame(f.map, f.label);
  const RocCurve curve = acc.Curve();
  ASSERT_EQ(curve.points.size(), 201u);
  EXPECT_EQ(curve.obstacle_pixels, 20);
  EXPECT_EQ(curve.floor_pixels, 400 - 20 - 30);
  EXPECT_EQ(curve.gt_instances, 2);
  const RocPoint& p = curve.points[kAt025];
  EXPECT_DOUBLE_EQ(p.threshold, 0.25);
  EXPECT_DOUBLE_EQ(p.tpr, 10.0 / 20.0);  // 6 of A + 4 of B
  EXPECT_DOUBLE_EQ(p.fpr, 6.0 / 350.0);  // F only: U is not floor
  EXPECT_DOUBLE_EQ(p.itpr, 0.5);         // A (60%) yes, B (40%) no
  EXPECT_DOUBLE_EQ(p.mifp, 1.0);         // F; U dropped; A, B blobs on GT
  const RocPoint& q = curve.points[kAt0275];
  EXPECT_DOUBLE_EQ(q.fpr, 0.0);
  EXPECT_DOUBLE_EQ(q.mifp, 0.0);
  EXPECT_DOUBLE_EQ(q.itpr, 0.5);
  EXPECT_DOUBLE_EQ(curve.points[0].tpr, 0.5);      // map 0 is not > 0
  EXPECT_DOUBLE_EQ(curve.points[200].tpr, 0.0);    // nothing > 1
  EXPECT_DOUBLE_EQ(curve.points[170].itpr, 0.0);   // 0.85 > every obstacle value
}

TEST(Evaluation, AuthorsRuleCountsColumnSharesAsFalse) {
  HandMadeFrame f;
  EvaluationOptions paper, authors;
  authors.mifp_rule = MifpRule::kAuthorsCode;
  const FrameInstanceCounts a = CountInstances(f.map, f.label, authors);
  const FrameInstanceCounts p = CountInstances(f.map, f.label, paper);
  // The horizontal blob on A has every column's share 1/6 < 0.5: false under
  // the authors' code, true positive under the paper's rule. B's vertical
  // blob holds all of itself in one column: not false under either.
  EXPECT_EQ(p.false_instances[kAt025], 1);
  EXPECT_EQ(a.false_instances[kAt025], 2);
  EXPECT_EQ(p.false_instances[kAt0275], 0);
  EXPECT_EQ(a.false_instances[kAt0275], 1);
  EXPECT_EQ(a.detected_gt, p.detected_gt);  // ITPR is the same code in both
}

TEST(Evaluation, PoolsOverFrames) {
  HandMadeFrame f;
  MetricsAccumulator acc;
  acc.AddFrame(f.map, f.label);
  acc.AddFrame(cv::Mat::zeros(20, 20, CV_32F), cv::Mat::ones(20, 20, CV_8U));  // empty floor frame
  const RocCurve curve = acc.Curve();
  EXPECT_EQ(curve.frames, 2u);
  EXPECT_DOUBLE_EQ(curve.points[kAt025].mifp, 0.5);
  EXPECT_DOUBLE_EQ(curve.points[kAt025].fpr, 6.0 / 750.0);
  EXPECT_DOUBLE_EQ(curve.points[kAt025].tpr, 0.5);
}

// A detector-like map: a normalised sum of random boxes; random GT boxes,
// some unlabelled area.
void RandomFrame(std::mt19937* rng, cv::Mat* map, cv::Mat* label) {
  std::uniform_int_distribution<int> pos(0, 90), size(2, 30), value(2, 9);
  std::uniform_real_distribution<float> score(0.05f, 1.f);
  *map = cv::Mat::zeros(100, 120, CV_32F);
  *label = cv::Mat::ones(100, 120, CV_8U);
  for (int i = 0; i < 6; ++i) (*label)(cv::Rect(pos(*rng), pos(*rng), size(*rng), size(*rng)) & cv::Rect(0, 0, 120, 100)).setTo(value(*rng));
  (*label)(cv::Rect(pos(*rng), pos(*rng), size(*rng), size(*rng)) & cv::Rect(0, 0, 120, 100)).setTo(0);
  for (int i = 0; i < 25; ++i) (*map)(cv::Rect(pos(*rng), pos(*rng), size(*rng), size(*rng)) & cv::Rect(0, 0, 120, 100)) += score(*rng);
  double max_value;
  cv::minMaxLoc(*map, nullptr, &max_value);
  *map /= max_value;
}

TEST(Evaluation, UnionFindMatchesPerThresholdComponents) {
  std::mt19937 rng(7);
  EvaluationOptions options;
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat map, label;
    RandomFrame(&rng, &map, &label);
    const FrameInstanceCounts fast = CountInstances(map, label, options);
    const FrameInstanceCounts slow = CountInstancesPerThreshold(map, label, options);
    EXPECT_EQ(fast.gt_instances, slow.gt_instances);
    EXPECT_EQ(fast.detected_gt, slow.detected_gt) << "trial " << trial;
    EXPECT_EQ(fast.false_instances, slow.false_instances) << "trial " << trial;
  }
}

// One frame's measurement added to two pools gives each what AddFrame gives.
TEST(Evaluation, AddOfMeasuredFramesEqualsAddFrame) {
  std::mt19937 rng(3);
  MetricsAccumulator by_frame, by_measure;
  for (int trial = 0; trial < 5; ++trial) {
    cv::Mat map, label;
    RandomFrame(&rng, &map, &label);
    by_frame.AddFrame(map, label);
    by_measure.Add(MeasureFrame(map, label, by_measure.options()));
  }
  const RocCurve a = by_frame.Curve(), b = by_measure.Curve();
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.gt_instances, b.gt_instances);
  EXPECT_EQ(a.obstacle_pixels, b.obstacle_pixels);
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].tpr, b.points[i].tpr);
    EXPECT_EQ(a.points[i].fpr, b.points[i].fpr);
    EXPECT_EQ(a.points[i].itpr, b.points[i].itpr);
    EXPECT_EQ(a.points[i].mifp, b.points[i].mifp);
  }
  EvaluationOptions coarse;
  coarse.num_thresholds = 11;
  EXPECT_THROW(by_measure.Add(MeasureFrame(cv::Mat::zeros(4, 4, CV_32F), cv::Mat::ones(4, 4, CV_8U), coarse)), Error);
}

TEST(Evaluation, OperatingPointNearestTwoPercent) {
  RocCurve curve;
  const double fprs[] = {0.30, 0.05, 0.024, 0.017, 0.016, 0.0};
  for (int i = 0; i < 6; ++i) curve.points.push_back({0.1 * i, 0.9 - 0.1 * i, fprs[i], 0.5, 1.0});
  EXPECT_EQ(OperatingPointIndex(curve, 0.02), 3u);  // |0.017-0.02| < |0.024-0.02|
  EXPECT_DOUBLE_EQ(OperatingPoint(curve, 0.02).fpr, 0.017);
  EXPECT_EQ(OperatingPointIndex(curve, 0.5), 0u);
  curve.points[2].fpr = 0.023;  // tie 0.017 / 0.023: the first wins
  EXPECT_EQ(OperatingPointIndex(curve, 0.02), 2u);
  EXPECT_THROW(OperatingPoint(RocCurve{}, 0.02), Error);
}

TEST(Evaluation, CsvRoundTripAndAuthorsFile) {
  org::testing::TestDir dir;
  HandMadeFrame f;
  MetricsAccumulator acc;
  acc.AddFrame(f.map, f.label);
  const RocCurve curve = acc.Curve();
  WriteRocCsv(dir / "roc.csv", curve);
  const RocCurve back = ReadRocCsv(dir / "roc.csv");
  ASSERT_EQ(back.points.size(), 201u);
  EXPECT_NEAR(back.points[kAt025].fpr, 6.0 / 350.0, 1e-6);
  EXPECT_NEAR(back.points[kAt025].threshold, 0.25, 1e-9);
  const std::filesystem::path authors = "/work/shared/reference/authors_roc_org_test.csv";
  if (std::filesystem::exists(authors)) {
    const RocCurve ref = ReadRocCsv(authors);
    EXPECT_EQ(ref.points.size(), 201u);
    EXPECT_NEAR(OperatingPoint(ref).fpr, 0.02, 0.002);
  }
  std::ofstream(dir / "bad.csv") << "thresh,TPR,FPR,ITPR_IDR,MIFP_IFP\n0.0,1,2\n";
  EXPECT_THROW(ReadRocCsv(dir / "bad.csv"), FormatError);
}

TEST(Evaluation, RejectsMismatchedInputs) {
  MetricsAccumulator acc;
  EXPECT_THROW(acc.AddFrame(cv::Mat::zeros(10, 10, CV_32F), cv::Mat::ones(10, 11, CV_8U)), Error);
  EXPECT_THROW(MifpRuleFromString("matlab"), UsageError);
  EvaluationOptions bad;
  bad.threshold_step = 0;
  EXPECT_THROW(MetricsAccumulator{bad}, UsageError);
}

}  // namespace
}  // namespace org::eval
