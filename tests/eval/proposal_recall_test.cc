#include "eval/proposal_recall.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::eval {
namespace {

using ::testing::HasSubstr;
using org::testing::ErrorOf;

TEST(ParseProposalsCsv, RowsInFileOrder) {
  const auto rows = ParseProposalsCsv("x,y,w,h,objectness\n10.0,20.5,30,40,0.9\r\n\n1,2,3,4,0.95\n", "f.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], cv::Rect2f(10.f, 20.5f, 30.f, 40.f));
  EXPECT_EQ(rows[1], cv::Rect2f(1.f, 2.f, 3.f, 4.f));
  EXPECT_TRUE(ParseProposalsCsv("x,y,w,h,objectness\n", "f.csv").empty());
}

TEST(ParseProposalsCsv, BadInputNamesTheFileAndLine) {
  EXPECT_THAT(ErrorOf([] { ParseProposalsCsv("", "a.csv"); }), HasSubstr("a.csv"));
  EXPECT_THAT(ErrorOf([] { ParseProposalsCsv("x,y,w,h\n1,2,3,4\n", "a.csv"); }), HasSubstr("header"));
  const std::string short_row = ErrorOf([] { ParseProposalsCsv("x,y,w,h,objectness\n1,2,3,4,0.5\n1,2,3,4\n", "b.csv"); });
  EXPECT_THAT(short_row, HasSubstr("b.csv"));
  EXPECT_THAT(short_row, HasSubstr("3"));
  EXPECT_THAT(short_row, HasSubstr("five finite numbers"));
  EXPECT_THAT(ErrorOf([] { ParseProposalsCsv("x,y,w,h,objectness\n1,2,3,4,0.5,6\n", "c.csv"); }),
              HasSubstr("five finite numbers"));
  EXPECT_THAT(ErrorOf([] { ParseProposalsCsv("x,y,w,h,objectness\n1,2,abc,4,0.5\n", "c.csv"); }),
              HasSubstr("five finite numbers"));
  EXPECT_THAT(ErrorOf([] { ParseProposalsCsv("x,y,w,h,objectness\n1,2,nan,4,0.5\n", "c.csv"); }),
              HasSubstr("five finite numbers"));
  EXPECT_THAT(ErrorOf([] { ParseProposalsCsv("x,y,w,h,objectness\n1,2,-3,4,0.5\n", "c.csv"); }),
              HasSubstr("negative"));
}

// A 1920 x 1080 label with a 20 x 10 px wallet (small: 200 px) and a 40 x 40
// px box (large), a floor around them.
cv::Mat TwoObstacles() {
  cv::Mat label(1080, 1920, CV_8U, cv::Scalar(1));
  label(cv::Rect(100, 100, 20, 10)).setTo(2);
  label(cv::Rect(500, 500, 40, 40)).setTo(3);
  return label;
}

TEST(ProposalRecall, CountsTheFirstRowsAtEachIoUBySizeAndType) {
  ProposalRecallOptions options;
  options.tops = {1, 2, 3};
  options.ious = {0.5, 0.7};
  ProposalRecall recall(options);
  const std::vector<cv::Rect2f> rows = {
      cv::Rect2f(100, 100, 20, 16),  // the wallet at IoU 200 / 320 = 0.625
      cv::Rect2f(500, 500, 40, 40),  // the box exactly
      cv::Rect2f(100, 100, 20, 11),  // the wallet at 0.91
  };
  recall.AddFrame(TwoObstacles(), rows, {{2, "wallet"}, {3, "box"}});
  EXPECT_EQ(recall.frames(), 1u);
  EXPECT_EQ(recall.Instances("all"), 2u);
  EXPECT_EQ(recall.Instances("small"), 1u);
  EXPECT_EQ(recall.Instances("large"), 1u);
  EXPECT_EQ(recall.Instances("type wallet"), 1u);
  // The wallet: found at 0.5 from the first row, at 0.7 from the third.
  EXPECT_DOUBLE_EQ(recall.Recall("small", 0, 0), 1.0);
  EXPECT_DOUBLE_EQ(recall.Recall("small", 1, 1), 0.0);
  EXPECT_DOUBLE_EQ(recall.Recall("small", 1, 2), 1.0);
  // The box: from the second row.
  EXPECT_DOUBLE_EQ(recall.Recall("type box", 1, 0), 0.0);
  EXPECT_DOUBLE_EQ(recall.Recall("type box", 1, 1), 1.0);
  EXPECT_DOUBLE_EQ(recall.Recall("all", 1, 1), 0.5);
  EXPECT_DOUBLE_EQ(recall.Recall("all", 1, 2), 1.0);
  EXPECT_DOUBLE_EQ(recall.Recall("nothing", 0, 0), 0.0);
  const std::string table = recall.Table();
  EXPECT_THAT(table, HasSubstr("type wallet"));
  EXPECT_THAT(table, HasSubstr("0.70@3"));
  const nlohmann::json j = recall.Json();
  EXPECT_EQ(j["groups"]["all"]["instances"], 2);
  EXPECT_EQ(j["groups"]["all"]["recall"].size(), 6u);
}

// Instances are 8-connected components of label > 1 (two labels touching
// diagonally are one), small is scaled by the image area, and a frame
// without rows finds nothing.
TEST(ProposalRecall, InstancesAreEightConnectedAndSmallScalesWithTheImage) {
  cv::Mat label(360, 640, CV_8U, cv::Scalar(1));
  label(cv::Rect(10, 10, 10, 10)).setTo(2);
  label(cv::Rect(20, 20, 10, 10)).setTo(3);  // touches the first at a corner
  label(cv::Rect(300, 100, 12, 12)).setTo(2);  // 144 px: >= 1000 / 9 at 640 x 360
  ProposalRecall recall;
  recall.AddFrame(label, {cv::Rect2f(10, 10, 20, 20)});
  EXPECT_EQ(recall.Instances("all"), 2u);
  EXPECT_EQ(recall.Instances("small"), 0u);
  EXPECT_DOUBLE_EQ(recall.Recall("all", 1, 0), 0.5);
  recall.AddFrame(label, {});
  EXPECT_EQ(recall.Instances("all"), 4u);
  EXPECT_DOUBLE_EQ(recall.Recall("all", 1, 2), 0.25);
}

TEST(ProposalRecallOptions, Check) {
  ProposalRecallOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.tops = {1000, 300};
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, HasSubstr("increasing"));
  o = ProposalRecallOptions();
  o.ious = {1.5};
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THROW({ const ProposalRecall bad(o); }, UsageError);
}

// A dataset of one sequence with two labelled frames, and a detect output
// folder with the CSV of one of them: that frame is scored, the other
// counted as missing; a folder without any CSV is an error naming it.
TEST(RunProposalRecall, ReadsTheCsvsWhereDetectWritesThem) {
  org::testing::TestDir dir;
  const SequenceId id{"test", "01_Hall_Tiles", "001"};
  {
    SequenceWriter writer(dir.path() / "root", id);
    for (int k = 0; k < 2; ++k) {
      OdometryRecord odometry;
      odometry.time = k * 0.1;
      TimestampRecord timestamp;
      timestamp.image_time = timestamp.odometry_time = k * 0.1;
      writer.AddFrame(cv::Mat(1080, 1920, CV_8UC3, cv::Scalar(90, 90, 90)), odometry, timestamp, TwoObstacles());
    }
    writer.Finish();
  }
  const auto out = dir.path() / "det";
  const auto csv_dir = out / id.split / id.scene / id.seq;
  std::filesystem::create_directories(csv_dir);
  const Sequence sequence = Sequence::Open(dir.path() / "root", id);
  EXPECT_THAT(ErrorOf([&] { RunProposalRecall({dir.path() / "root"}, "test", out, {}, true); }),
              HasSubstr(out.string()));
  EXPECT_THAT(ErrorOf([&] { RunProposalRecall({dir.path() / "root"}, "train", out, {}, true); }),
              HasSubstr("no labelled frames"));
  WriteFileAtomic(csv_dir / (sequence.frames()[1].name + "_proposals.csv"),
                  "x,y,w,h,objectness\n500,500,40,40,0.9\n");
  const ProposalRecallRun run = RunProposalRecall({dir.path() / "root"}, "test", out, {}, true);
  EXPECT_EQ(run.labelled_frames, 2u);
  EXPECT_EQ(run.missing_csv, 1u);
  EXPECT_EQ(run.recall.frames(), 1u);
  EXPECT_EQ(run.recall.Instances("all"), 2u);
  EXPECT_DOUBLE_EQ(run.recall.Recall("large", 1, 0), 1.0);
  EXPECT_DOUBLE_EQ(run.recall.Recall("small", 0, 2), 0.0);
}

}  // namespace
}  // namespace org::eval
