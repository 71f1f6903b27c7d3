#include "eval/instance_breakdown.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::eval {
namespace {

constexpr size_t kAt05 = 100;  // threshold index of 0.5 (step 0.005)

const InstanceGroup& Group(const std::vector<InstanceGroup>& groups, const std::string& name) {
  for (const InstanceGroup& g : groups) {
    if (g.name == name) return g;
  }
  throw Error("no group " + name);
}

// 100 x 60 floor: a bottle (label 2, 10 x 10) with the map at 0.9, and a
// cable (label 3, 2 x 30) with only 40% of it at 0.9.
struct TwoObstacles {
  cv::Mat map = cv::Mat::zeros(60, 100, CV_32F);
  cv::Mat label = cv::Mat::ones(60, 100, CV_8U);
  LabelTypes types = {{2, "bottle"}, {3, "cable"}};
  TwoObstacles() {
    label(cv::Rect(10, 10, 10, 10)).setTo(2);
    map(cv::Rect(10, 10, 10, 10)).setTo(0.9f);
    label(cv::Rect(50, 10, 2, 30)).setTo(3);
    map(cv::Rect(50, 10, 2, 12)).setTo(0.9f);
  }
};

TEST(InstanceBreakdown, TwoTypesOneFoundOneMissed) {
  TwoObstacles f;
  InstanceBreakdown breakdown;
  breakdown.AddFrame(f.map, f.label, &f.types, /*paired=*/true);
  const BreakdownSummary s = breakdown.Finish(kAt05);
  EXPECT_DOUBLE_EQ(s.threshold, 0.5);
  ASSERT_TRUE(s.has_types);
  ASSERT_EQ(s.by_type.size(), 2u);  // no "unknown" row: every instance has a type
  EXPECT_EQ(s.by_type[0].name, "bottle");
  EXPECT_EQ(s.by_type[0].instances, 1);
  EXPECT_EQ(s.by_type[0].found, 1);
  EXPECT_EQ(s.by_type[1].name, "cable");
  EXPECT_EQ(s.by_type[1].instances, 1);
  EXPECT_EQ(s.by_type[1].found, 0);
  EXPECT_EQ(Group(s.by_size, "<300").instances, 2);
  EXPECT_EQ(Group(s.by_size, "<300").found, 1);
  // At 0.95 neither is found.
  EXPECT_EQ(breakdown.Finish(190).by_type[0].found, 0);
}

TEST(InstanceBreakdown, ComponentSplitByLabelValueTakesTheMajority) {
  cv::Mat label = cv::Mat::ones(40, 60, CV_8U);
  label(cv::Rect(5, 5, 6, 10)).setTo(2);   // 60 px of a bottle ...
  label(cv::Rect(11, 5, 4, 10)).setTo(3);  // ... touching 40 px of a cable: one component, a bottle
  label(cv::Rect(30, 5, 5, 4)).setTo(3);   // 20 px cable ...
  label(cv::Rect(35, 5, 5, 4)).setTo(4);   // ... and 20 px of a stool: a tie goes to the smaller value
  label(cv::Rect(30, 20, 3, 3)).setTo(7);  // a value the types do not name
  const LabelTypes types = {{2, "bottle"}, {3, "cable"}, {4, "stool"}};
  InstanceBreakdown breakdown;
  breakdown.AddFrame(cv::Mat::zeros(40, 60, CV_32F), label, &types, false);
  const BreakdownSummary s = breakdown.Finish(kAt05);
  ASSERT_EQ(s.by_type.size(), 3u);
  EXPECT_EQ(Group(s.by_type, "bottle").instances, 1);
  EXPECT_EQ(Group(s.by_type, "cable").instances, 1);
  EXPECT_EQ(s.by_type.back().name, "unknown");
  EXPECT_EQ(s.by_type.back().instances, 1);
  EXPECT_EQ(s.paired.frames + s.unpaired.frames, 1u);
  EXPECT_EQ(s.unpaired.gt_instances, 3);
}

TEST(InstanceBreakdown, SizeBinsByLabelArea) {
  cv::Mat label = cv::Mat::ones(200, 300, CV_8U);
  label(cv::Rect(0, 0, 299, 1)).setTo(2);      // 299 px: "<300"
  label(cv::Rect(0, 10, 30, 10)).setTo(2);     // 300 px: "300-1k"
  label(cv::Rect(0, 30, 100, 10)).setTo(2);    // 1000 px: "1k-4k"
  label(cv::Rect(0, 50, 100, 40)).setTo(2);    // 4000 px: ">=4k"
  cv::Mat map = cv::Mat::zeros(label.size(), CV_32F);
  map(cv::Rect(0, 50, 100, 21)).setTo(1.f);    // 2100 of 4000: found
  map(cv::Rect(0, 30, 100, 5)).setTo(1.f);     // exactly half of 1000: missed
  InstanceBreakdown breakdown;
  breakdown.AddFrame(map, label, nullptr, true);
  const BreakdownSummary s = breakdown.Finish(kAt05);
  EXPECT_FALSE(s.has_types);
  EXPECT_TRUE(s.by_type.empty());
  EXPECT_FALSE(s.ToJson().contains("by_type"));
  ASSERT_EQ(s.by_size.size(), 4u);
  for (const InstanceGroup& g : s.by_size) EXPECT_EQ(g.instances, 1) << g.name;
  EXPECT_EQ(Group(s.by_size, "1k-4k").found, 0);
  EXPECT_EQ(Group(s.by_size, ">=4k").found, 1);
  EXPECT_DOUBLE_EQ(s.paired.point.itpr, 0.25);
  EXPECT_THAT(s.Table(), ::testing::ContainsRegex("without a partner +0 +0 +- +- +- +-"));
}

TEST(InstanceBreakdown, PairedAndUnpairedFramesApart) {
  TwoObstacles found_frame;  // paired: bottle found, cable missed, no false blob
  cv::Mat missed_map = cv::Mat::zeros(60, 100, CV_32F);
  missed_map(cv::Rect(70, 40, 5, 4)).setTo(0.8f);  // unpaired: nothing found, one false blob of 20 px
  InstanceBreakdown breakdown;
  breakdown.AddFrame(found_frame.map, found_frame.label, &found_frame.types, true);
  breakdown.AddFrame(missed_map, found_frame.label, &found_frame.types, false);
  const BreakdownSummary s = breakdown.Finish(kAt05);
  EXPECT_EQ(s.paired.frames, 1u);
  EXPECT_EQ(s.unpaired.frames, 1u);
  EXPECT_EQ(s.paired.gt_instances, 2);
  EXPECT_DOUBLE_EQ(s.paired.point.itpr, 0.5);
  EXPECT_DOUBLE_EQ(s.paired.point.mifp, 0.0);
  EXPECT_DOUBLE_EQ(s.paired.point.tpr, (100.0 + 24.0) / 160.0);
  EXPECT_DOUBLE_EQ(s.unpaired.point.itpr, 0.0);
  EXPECT_DOUBLE_EQ(s.unpaired.point.mifp, 1.0);
  EXPECT_DOUBLE_EQ(s.unpaired.point.tpr, 0.0);
  EXPECT_DOUBLE_EQ(s.unpaired.point.fpr, 20.0 / (6000 - 160));
  EXPECT_EQ(Group(s.by_type, "bottle").instances, 2);
  EXPECT_EQ(Group(s.by_type, "bottle").found, 1);
  const nlohmann::json j = s.ToJson();
  EXPECT_EQ(j["paired"]["frames"], 1);
  EXPECT_DOUBLE_EQ(j["unpaired"]["mifp"].get<double>(), 1.0);
  EXPECT_EQ(j["by_type"][0]["type"], "bottle");
  EXPECT_THAT(s.Table(), ::testing::HasSubstr("without a partner"));
}

// Random detector-like frames: the groups add up to the evaluation's ITPR at
// every threshold, and paired + unpaired pool to its counts.
TEST(InstanceBreakdown, AddsUpToTheEvaluation) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pos(0, 90), size(2, 30), value(2, 6);
  std::uniform_real_distribution<float> score(0.05f, 1.f);
  EvaluationOptions options;
  MetricsAccumulator all(options);
  InstanceBreakdown breakdown(options);
  const LabelTypes types = {{2, "box"}, {3, "cable"}, {4, "stool"}};
  for (int frame = 0; frame < 12; ++frame) {
    cv::Mat map = cv::Mat::zeros(100, 120, CV_32F), label = cv::Mat::ones(100, 120, CV_8U);
    const cv::Rect image(0, 0, 120, 100);
    for (int i = 0; i < 6; ++i) label(cv::Rect(pos(rng), pos(rng), size(rng), size(rng)) & image).setTo(value(rng));
    label(cv::Rect(pos(rng), pos(rng), size(rng), size(rng)) & image).setTo(0);
    for (int i = 0; i < 25; ++i) map(cv::Rect(pos(rng), pos(rng), size(rng), size(rng)) & image) += score(rng);
    double max_value;
    cv::minMaxLoc(map, nullptr, &max_value);
    map /= max_value;
    const FrameMetrics m = MeasureFrame(map, label, options);
    all.Add(m);
    breakdown.AddFrame(map, label, &types, frame % 3 != 0, m);
  }
  const RocCurve curve = all.Curve();
  for (size_t i = 0; i < curve.points.size(); i += 7) {
    const BreakdownSummary s = breakdown.Finish(i);
    long long by_size = 0, by_type = 0, instances = 0;
    for (const InstanceGroup& g : s.by_size) {
      by_size += g.found;
      instances += g.instances;
    }
    for (const InstanceGroup& g : s.by_type) by_type += g.found;
    ASSERT_EQ(instances, curve.gt_instances);
    EXPECT_EQ(by_size, by_type);
    EXPECT_NEAR(static_cast<double>(by_size) / instances, curve.points[i].itpr, 1e-12) << "threshold " << i;
    EXPECT_EQ(s.paired.frames, 8u);
    EXPECT_NEAR(s.paired.point.mifp * 8 + s.unpaired.point.mifp * 4, curve.points[i].mifp * 12, 1e-9);
    EXPECT_NEAR(s.paired.point.itpr * s.paired.gt_instances + s.unpaired.point.itpr * s.unpaired.gt_instances,
                curve.points[i].itpr * curve.gt_instances, 1e-9);
  }
}

TEST(InstanceBreakdown, RejectsBadInputs) {
  TwoObstacles f;
  InstanceBreakdown breakdown;
  EXPECT_THROW(breakdown.AddFrame(f.map, f.label(cv::Rect(0, 0, 50, 50)).clone(), nullptr, true), Error);
  const FrameMetrics other = MeasureFrame(cv::Mat::zeros(60, 100, CV_32F), cv::Mat::ones(60, 100, CV_8U), {});
  EXPECT_THROW(breakdown.AddFrame(f.map, f.label, nullptr, true, other), Error);  // 0 instances, not 2
  EXPECT_THROW(breakdown.Finish(201), Error);
}

}  // namespace
}  // namespace org::eval
