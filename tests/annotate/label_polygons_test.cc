#include "annotate/label_polygons.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/annotate/annotate_fixture.h"
#include "tests/support/test_dir.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;

LabelPolygon Poly(int label, std::vector<Eigen::Vector2d> points) { return LabelPolygon{label, std::move(points)}; }

TEST(RasterizePolygonTest, PixelCentresInsideHalfOpen) {
  cv::Mat label = cv::Mat::zeros(10, 10, CV_8UC1);
  RasterizePolygon(Poly(1, {{1.5, 1.5}, {4.5, 1.5}, {4.5, 4.5}, {1.5, 4.5}}), &label);
  EXPECT_EQ(cv::countNonZero(label), 9);  // centres 2..4 x 2..4
  EXPECT_EQ(label.at<uint8_t>(2, 2), 1);
  EXPECT_EQ(label.at<uint8_t>(4, 4), 1);
  EXPECT_EQ(label.at<uint8_t>(5, 4), 0);
  EXPECT_EQ(label.at<uint8_t>(1, 2), 0);
}

TEST(RasterizePolygonTest, AdjacentPolygonsTileWithoutOverlapOrGap) {
  cv::Mat label = cv::Mat::zeros(8, 8, CV_8UC1);
  RasterizePolygon(Poly(2, {{0, 0}, {4, 0}, {4, 4}, {0, 4}}), &label);
  RasterizePolygon(Poly(3, {{4, 0}, {8, 0}, {8, 4}, {4, 4}}), &label);
  EXPECT_EQ(cv::countNonZero(label == 2), 16);
  EXPECT_EQ(cv::countNonZero(label == 3), 16);
}

TEST(RasterizePolygonTest, TriangleClippedAndEvenOdd) {
  cv::Mat label = cv::Mat::zeros(6, 6, CV_8UC1);
  // A triangle reaching outside the image is clipped, not an error.
  RasterizePolygon(Poly(5, {{-10, -10}, {20, -10}, {-10, 20}}), &label);
  EXPECT_EQ(label.at<uint8_t>(0, 0), 5);
  EXPECT_EQ(label.at<uint8_t>(5, 5), 0);  // x + y = 10 is on the far side of the hypotenuse
  // A self-overlapping "bow tie" fills both lobes (even-odd).
  cv::Mat tie = cv::Mat::zeros(11, 11, CV_8UC1);
  RasterizePolygon(Poly(1, {{0, 0}, {10, 10}, {10, 0}, {0, 10}}), &tie);
  EXPECT_EQ(tie.at<uint8_t>(5, 1), 1);
  EXPECT_EQ(tie.at<uint8_t>(1, 5), 0);
}

class ImportTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::WriteTestDataset(root(), 3, 20, 10); }
  fs::path root() const { return dir_.path() / "root"; }
  fs::path Write(const std::string& text) {
    const fs::path p = dir_.path() / "polygons.json";
    WriteFileAtomic(p, text);
    return p;
  }
  fs::path LabelPath(int frame) const { return SequencePaths{root(), testing::kTestSequence}.LabelPath(frame); }
  ::org::testing::TestDir dir_;
};

TEST_F(ImportTest, WritesLabelPngs) {
  ImportPolygonsOptions o;
  o.polygons_path = Write(R"({"format": "org-label-polygons/1", "root": "root", "frames": [
      {"split": "train", "scene": "01_Hall", "seq": "001", "frame": 2,
       "polygons": [{"label": 1, "points": [[0, 0], [20, 0], [20, 10], [0, 10]]},
                    {"label": 4, "points": [[2, 2], [6, 2], [6, 6], [2, 6]]}]}]})");
  o.quiet = true;
  const ImportPolygonsSummary s = RunImportPolygonsImpl(o);
  EXPECT_EQ(s.frames_written, 1);
  EXPECT_EQ(s.polygons_painted, 2);
  const cv::Mat label = cv::imread(LabelPath(2).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(label.type(), CV_8UC1);
  ASSERT_EQ(label.size(), cv::Size(20, 10));
  EXPECT_EQ(cv::countNonZero(label == 4), 16);
  EXPECT_EQ(cv::countNonZero(label == 1), 200 - 16);
  EXPECT_FALSE(fs::exists(LabelPath(1)));
}

TEST_F(ImportTest, MergeKeepsExistingPixels) {
  cv::Mat existing(10, 20, CV_8UC1, cv::Scalar(1));
  WriteImageAtomic(LabelPath(1), existing);
  ImportPolygonsOptions o;
  o.root = root();
  o.merge = true;
  o.quiet = true;
  o.polygons_path = Write(R"({"format": "org-label-polygons/1", "frames": [
      {"split": "train", "scene": "01_Hall", "seq": "001", "frame": 1,
       "polygons": [{"label": 2, "points": [[0, 0], [4, 0], [4, 4], [0, 4]]}]}]})");
  RunImportPolygonsImpl(o);
  const cv::Mat label = cv::imread(LabelPath(1).string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(label == 2), 16);
  EXPECT_EQ(cv::countNonZero(label == 1), 200 - 16);
}

TEST_F(ImportTest, BadEntryNamesKeyAndWritesNothing) {
  ImportPolygonsOptions o;
  o.root = root();
  o.quiet = true;
  const std::string good = R"({"split": "train", "scene": "01_Hall", "seq": "001", "frame": 1,
       "polygons": [{"label": 1, "points": [[0, 0], [4, 0], [4, 4]]}]})";
  auto expect_error = [&](const std::string& second, const std::string& fragment) {
    o.polygons_path = Write(R"({"format": "org-label-polygons/1", "frames": [)" + good + "," + second + "]}");
    try {
      RunImportPolygonsImpl(o);
      ADD_FAILURE() << "no error for " << second;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(fragment)) << second;
    }
    EXPECT_FALSE(fs::exists(LabelPath(1))) << second;
  };
  expect_error(R"({"split": "train", "scene": "01_Hall", "seq": "001", "frame": 2,
       "polygons": [{"label": 300, "points": [[0, 0], [4, 0], [4, 4]]}]})",
               "frames[1].polygons[0].label");
  expect_error(R"({"split": "train", "scene": "01_Hall", "seq": "001", "frame": 2,
       "polygons": [{"label": 1, "points": [[0, 0], [4, 0]]}]})",
               "frames[1].polygons[0].points");
  expect_error(R"({"split": "train", "scene": "01_Hall", "seq": "001", "frame": 9, "polygons": []})", "no image");
  expect_error(R"({"split": "train", "scene": "..", "seq": "001", "frame": 1, "polygons": []})", "plain folder");
  o.polygons_path = Write("{ not json");
  EXPECT_THROW(RunImportPolygonsImpl(o), FormatError);
  o.polygons_path = Write(R"({"format": "other/1", "frames": []})");
  EXPECT_THROW(RunImportPolygonsImpl(o), FormatError);
}

}  // namespace
}  // namespace org::annotate
