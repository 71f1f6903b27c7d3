// Object-id images: path, round trip, absent file, and bad files named.

#include "capture/dataset/object_ids.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

using ::testing::HasSubstr;
using testing::ErrorOf;
using testing::TestDir;

SequencePaths Paths(const std::filesystem::path& root) { return SequencePaths{root, {"train", "03_Hall_Wood", "002"}}; }

cv::Mat TestIds(cv::Size size) {
  cv::Mat ids(size, CV_16UC1, cv::Scalar(1));
  ids(cv::Rect(2, 1, 5, 4)).setTo(300);
  ids.at<uint16_t>(0, 0) = 0;
  ids.at<uint16_t>(size.height - 1, size.width - 1) = 65535;
  return ids;
}

TEST(ObjectIds, PathFollowsTheLabelLayout) {
  const SequencePaths p = Paths("/data");
  EXPECT_EQ(ObjectIdsPath(p, 12).string(), "/data/objects/train/03_Hall_Wood/03_Hall_Wood_002_0000012_objectIds.png");
}

TEST(ObjectIds, Roundtrip) {
  TestDir dir;
  const SequencePaths p = Paths(dir.path());
  const cv::Mat ids = TestIds(cv::Size(16, 12));
  WriteObjectIds(p, 3, ids);
  const std::optional<cv::Mat> back = ReadObjectIds(p, 3, cv::Size(16, 12));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->type(), CV_16UC1);
  EXPECT_EQ(cv::norm(*back, ids, cv::NORM_INF), 0.0);
}

TEST(ObjectIds, AbsentFileIsNullopt) {
  TestDir dir;
  EXPECT_FALSE(ReadObjectIds(Paths(dir.path()), 1, cv::Size(16, 12)).has_value());
}

TEST(ObjectIds, EightBitFileIsAFormatErrorNamingIt) {
  TestDir dir;
  const SequencePaths p = Paths(dir.path());
  WriteImageAtomic(ObjectIdsPath(p, 1), cv::Mat(12, 16, CV_8UC1, cv::Scalar(1)));
  EXPECT_THROW(ReadObjectIds(p, 1, cv::Size(16, 12)), FormatError);
  const std::string message = ErrorOf([&] { ReadObjectIds(p, 1, cv::Size(16, 12)); });
  EXPECT_THAT(message, HasSubstr(ObjectIdsPath(p, 1).string()));
  EXPECT_THAT(message, HasSubstr("16-bit"));
}

TEST(ObjectIds, ColourOrWrongSizeOrGarbageIsAFormatError) {
  TestDir dir;
  const SequencePaths p = Paths(dir.path());
  WriteImageAtomic(ObjectIdsPath(p, 1), cv::Mat(12, 16, CV_16UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THROW(ReadObjectIds(p, 1, cv::Size(16, 12)), FormatError);
  WriteObjectIds(p, 2, TestIds(cv::Size(16, 12)));
  EXPECT_THROW(ReadObjectIds(p, 2, cv::Size(20, 12)), FormatError);
  EXPECT_THAT(ErrorOf([&] { ReadObjectIds(p, 2, cv::Size(20, 12)); }),
              HasSubstr(ObjectIdsPath(p, 2).string() + ":0: object-id image is 16x12"));
  WriteFileAtomic(ObjectIdsPath(p, 3), "not a png");
  EXPECT_THROW(ReadObjectIds(p, 3, cv::Size(16, 12)), FormatError);
}

TEST(ObjectIds, WriteRefusesOtherTypes) {
  TestDir dir;
  EXPECT_THROW(WriteObjectIds(Paths(dir.path()), 1, cv::Mat(4, 4, CV_8UC1, cv::Scalar(1))), Error);
}

}  // namespace
}  // namespace org
