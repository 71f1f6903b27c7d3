#include "annotate/label_stats.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/annotate/annotate_fixture.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

TEST(LabelStatsTest, CountsClassesInstancesAndIds) {
  ::org::testing::TestDir dir;
  testing::WriteTestDataset(dir.path(), 4, 10, 10);
  const SequencePaths paths{dir.path(), testing::kTestSequence};
  cv::Mat a = cv::Mat::zeros(10, 10, CV_8UC1);
  a(cv::Rect(0, 5, 10, 5)).setTo(1);  // 50 floor
  a(cv::Rect(0, 0, 2, 2)).setTo(2);   // two separate blobs of id 2: two instances, one id
  a(cv::Rect(6, 0, 2, 2)).setTo(2);
  a(cv::Rect(3, 3, 2, 2)).setTo(5);   // touches nothing: a third instance
  WriteImageAtomic(paths.LabelPath(1), a);
  cv::Mat b(10, 10, CV_8UC1, cv::Scalar(1));
  b.at<uint8_t>(0, 0) = 3;
  b.at<uint8_t>(1, 1) = 4;  // diagonal neighbours: one 8-connected instance, two ids
  WriteImageAtomic(paths.LabelPath(3), b);

  LabelStatsOptions o;
  o.root = dir.path();
  o.quiet = true;
  const LabelStats s = RunLabelStatsImpl(o);
  ASSERT_EQ(s.sequences.size(), 1u);
  EXPECT_EQ(s.total.frames, 4u);
  EXPECT_EQ(s.total.labelled, 2u);
  EXPECT_EQ(s.total.pixels[0], 100u - 50 - 12);
  EXPECT_EQ(s.total.pixels[1], 50u + 98);
  EXPECT_EQ(s.total.pixels[2], 12u + 2);
  EXPECT_EQ(s.total.instances, 3u + 1);
  EXPECT_EQ(s.total.obstacle_ids, 2u + 2);
  EXPECT_THAT(s.Table(), ::testing::HasSubstr("train/01_Hall/001"));
  EXPECT_THAT(s.Table(), ::testing::HasSubstr("total"));
}

TEST(LabelStatsTest, FilterWithoutMatchNamesIt) {
  ::org::testing::TestDir dir;
  testing::WriteTestDataset(dir.path(), 2, 8, 8);
  LabelStatsOptions o;
  o.root = dir.path();
  o.filter.scene = "nowhere";
  try {
    RunLabelStatsImpl(o);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("scene 'nowhere'"));
  }
}

}  // namespace
}  // namespace org::annotate
