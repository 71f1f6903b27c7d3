#include "calib/view_selection.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

TargetView Grid(double dx, int n = 20) {
  TargetView v;
  v.name = "dx" + std::to_string(dx);
  v.image_width = 640;
  v.image_height = 480;
  for (int i = 0; i < n; ++i) {
    v.corners.push_back({i, Eigen::Vector3d(i * 0.01, 0, 0), Eigen::Vector2d(100 + 10 * i + dx, 200)});
  }
  return v;
}

TEST(ViewSelection, DropsTooFewCornersAndNearDuplicates) {
  ViewSelectionOptions o;
  o.min_corners = 12;
  o.min_corner_motion = 0.01;  // 8 px at 640x480
  ViewSelector s(o);
  EXPECT_EQ(s.Consider(Grid(0)), "");
  EXPECT_NE(s.Consider(Grid(2)).find("too similar"), std::string::npos);
  EXPECT_EQ(s.Consider(Grid(30)), "");
  EXPECT_NE(s.Consider(Grid(60, 5)).find("too few corners (5 < 12)"), std::string::npos);
  EXPECT_EQ(s.kept().size(), 2u);
}

TEST(ViewSelection, ThumbnailSkipsIdenticalFrames) {
  ViewSelector s({});
  cv::Mat a(240, 320, CV_8UC1, cv::Scalar(100));
  cv::circle(a, {100, 100}, 40, cv::Scalar(255), -1);
  EXPECT_FALSE(s.SkipBeforeDetection(a));
  ASSERT_EQ(s.Consider(Grid(0)), "");
  EXPECT_TRUE(s.SkipBeforeDetection(a.clone()));
  cv::Mat b = a.clone();
  cv::circle(b, {220, 150}, 50, cv::Scalar(0), -1);
  EXPECT_FALSE(s.SkipBeforeDetection(b));
}

TEST(ViewSelection, ResolvesImageFoldersAndRejectsOthers) {
  org::testing::TestDir dir;
  WriteImageAtomic(dir / "imgs" / "b.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)));
  WriteImageAtomic(dir / "imgs" / "a.jpg", cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)));
  const ImageSource src = ResolveImageSource(dir / "imgs");
  EXPECT_EQ(src.kind, ImageSourceKind::kImageFolder);
  ASSERT_EQ(src.images.size(), 2u);
  EXPECT_EQ(src.images[0].filename(), "a.jpg");
  int n = 0;
  ForEachFrame(src, {}, [&](const std::string& name, const cv::Mat& img) {
    EXPECT_EQ(img.channels(), 1);
    EXPECT_FALSE(name.empty());
    return ++n < 10;
  });
  EXPECT_EQ(n, 2);
  EXPECT_THROW(ResolveImageSource(dir / "missing"), Error);
  std::filesystem::create_directories(dir / "empty");
  EXPECT_THROW(ResolveImageSource(dir / "empty"), Error);
  WriteFileAtomic(dir / "notavideo.txt", "hello");
  EXPECT_THROW(ResolveImageSource(dir / "notavideo.txt"), Error);
}

}  // namespace
}  // namespace org::calib
