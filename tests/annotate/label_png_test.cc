#include "annotate/label_png.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace org::annotate {
namespace {

std::string Png(const cv::Mat& image) {
  std::vector<uchar> buf;
  cv::imencode(".png", image, buf);
  return std::string(buf.begin(), buf.end());
}

TEST(LabelPngTest, AcceptsExactlyAnEightBitLabelOfTheFrameSize) {
  cv::Mat label(4, 8, CV_8UC1, cv::Scalar(1));
  label.at<uint8_t>(3, 7) = 9;
  std::string why;
  const auto decoded = DecodeLabelPng(Png(label), 8, 4, &why);
  ASSERT_TRUE(decoded) << why;
  EXPECT_EQ(decoded->at<uint8_t>(3, 7), 9);

  EXPECT_FALSE(DecodeLabelPng(Png(label), 9, 4, &why));
  EXPECT_EQ(why, "expected an 8-bit single-channel PNG of 9x4, got a PNG of 8x4");
  EXPECT_FALSE(DecodeLabelPng(Png(cv::Mat(4, 8, CV_8UC3, cv::Scalar(1, 2, 3))), 8, 4, &why));
  EXPECT_NE(why.find("got 3 channel(s) of 8 bits"), std::string::npos) << why;
  EXPECT_FALSE(DecodeLabelPng(Png(cv::Mat(4, 8, CV_16UC1, cv::Scalar(1))), 8, 4, &why));
  EXPECT_NE(why.find("of 16 bits"), std::string::npos) << why;
  EXPECT_FALSE(DecodeLabelPng(std::string(32, '\0'), 8, 4, &why));
  EXPECT_NE(why.find("without the PNG signature"), std::string::npos);
  EXPECT_FALSE(DecodeLabelPng("", 8, 4, &why));
}

// Seen while writing label_png_fuzz: a header claiming a huge image made
// OpenCV allocate it (up to its 2^30-pixel limit) before the size was
// compared. Now the IHDR size is compared first and nothing is decoded.
TEST(LabelPngTest, HugeHeaderIsRefusedBeforeDecoding) {
  std::string png = Png(cv::Mat(4, 8, CV_8UC1, cv::Scalar(1)));
  ASSERT_EQ(png.substr(12, 4), "IHDR");
  for (int i : {16, 20}) png.replace(i, 4, std::string("\x00\x00\xea\x60", 4));  // 60000
  std::string why;
  EXPECT_FALSE(DecodeLabelPng(png, 8, 4, &why));
  EXPECT_EQ(why, "expected an 8-bit single-channel PNG of 8x4, got a PNG of 60000x60000");
  EXPECT_FALSE(DecodeLabelPng(png.substr(0, 20), 8, 4, &why));
  EXPECT_NE(why.find("without an IHDR chunk"), std::string::npos);
}

}  // namespace
}  // namespace org::annotate
