// The recorder's fixed-filter PNG encoder: every filter and strategy decodes
// (cv::imdecode, i.e. libpng) to the exact input, colour and grey, odd sizes.

#include "capture/png_encoder.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace org {
namespace {

cv::Mat RandomImage(int rows, int cols, int type, uint64_t seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  // A smooth part too, so that filters and matches matter.
  for (int y = 0; y < rows / 2; ++y) m.row(y).setTo(cv::Scalar::all((y * 7) % 256));
  return m;
}

void ExpectRoundTrip(const cv::Mat& image, const PngEncoderOptions& o) {
  const std::vector<uint8_t> png = EncodePng(image, o);
  const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(back.empty()) << o.ToString();
  ASSERT_EQ(back.type(), image.type()) << o.ToString();
  ASSERT_EQ(back.size(), image.size()) << o.ToString();
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0) << o.ToString() << " " << image.size();
}

TEST(PngEncoder, EveryFilterAndStrategyDecodesExactly) {
  for (PngFilter filter : {PngFilter::kNone, PngFilter::kSub, PngFilter::kUp}) {
    for (const char* strategy : {"rle", "default", "filtered", "huffman"}) {
      for (int level : {0, 1, 6}) {
        PngEncoderOptions o;
        o.filter = filter;
        o.strategy = strategy;
        o.zlib_level = level;
        ExpectRoundTrip(RandomImage(37, 53, CV_8UC3, 1), o);
        ExpectRoundTrip(RandomImage(21, 10, CV_8UC1, 2), o);
      }
    }
  }
}

TEST(PngEncoder, TinyAndNonContinuousImages) {
  PngEncoderOptions o;
  ExpectRoundTrip(RandomImage(1, 1, CV_8UC3, 3), o);
  ExpectRoundTrip(RandomImage(1, 300, CV_8UC3, 4), o);
  ExpectRoundTrip(RandomImage(300, 1, CV_8UC1, 5), o);
  const cv::Mat big = RandomImage(80, 120, CV_8UC3, 6);
  ExpectRoundTrip(big(cv::Rect(7, 5, 61, 43)), o);  // a view: rows are not contiguous
}

TEST(PngEncoder, SubFilterShrinksSmoothImagesAndDefaultsAreRecorded) {
  cv::Mat ramp(120, 160, CV_8UC3);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<cv::Vec3b>(y, x) = cv::Vec3b(x, (x + y) % 256, y);
  PngEncoderOptions none, sub;
  none.filter = PngFilter::kNone;
  EXPECT_LT(EncodePng(ramp, sub).size() * 2, EncodePng(ramp, none).size());
  EXPECT_EQ(sub.ToString(), "filter sub, zlib level 1, strategy rle");
}

TEST(PngEncoder, RejectsBadInputAndOptions) {
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_16UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(EncodePng(cv::Mat()), Error);
  PngEncoderOptions o;
  std::string why;
  o.strategy = "fastest";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("fastest"), std::string::npos);
  o.strategy = "rle";
  o.zlib_level = 10;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("zlib_level"), std::string::npos);
}

}  // namespace
}  // namespace org
