// The thin-box search: boxes beyond the pool's aspect ratios.

#include "detect/thin_boxes.h"

#include <algorithm>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "detect/edge_map.h"
#include "tests/support/best_iou.h"

namespace org::detect {
namespace {

// A dark bar ten times wider than tall (a cable) on a mildly textured floor.
struct Bar {
  cv::Mat image;
  cv::Rect bar{200, 200, 100, 10};
};
Bar BarOnAFloor() {
  Bar s;
  s.image.create(360, 640, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(s.image, cv::RNG::NORMAL, cv::Scalar(150, 150, 150), cv::Scalar(4, 4, 4));
  cv::rectangle(s.image, s.bar, cv::Scalar(40, 50, 60), cv::FILLED);
  return s;
}

using org::testing::BestIoU;

TEST(ThinBoxes, FitABarThePoolsAspectRatiosCannot) {
  const Bar s = BarOnAFloor();
  const EdgeMap edges = CreateEdgeDetector({})->Detect(s.image);
  const ProposalOptions base;  // boxes up to 6 times wider than tall
  const EdgeBoxScorer scorer(edges, base);
  EXPECT_LT(BestIoU(scorer.Propose(), s.bar), 0.7);
  const ThinBoxOptions options;
  const std::vector<BoxProposal> thin = ProposeThinBoxes(scorer, base, options, {});
  ASSERT_FALSE(thin.empty());
  EXPECT_LE(thin.size(), static_cast<size_t>(options.count));
  EXPECT_GT(BestIoU(thin, s.bar), 0.75);  // a pixel out above and below, as EdgeBoxes has it
  for (size_t i = 0; i < thin.size(); ++i) {
    const cv::Rect2f& b = thin[i].box;
    EXPECT_GE(b.width / b.height, options.min_aspect_ratio) << b;
    EXPECT_LE(b.width / b.height, options.max_aspect_ratio) << b;
    if (i > 0) {
      EXPECT_GE(thin[i - 1].objectness, thin[i].objectness);
    }
  }
  // What is listed already is left out; none at count 0.
  std::vector<cv::Rect2f> listed;
  for (const BoxProposal& p : thin) listed.push_back(p.box);
  EXPECT_TRUE(ProposeThinBoxes(scorer, base, options, listed).empty());
  ThinBoxOptions off = options;
  off.count = 0;
  EXPECT_TRUE(ProposeThinBoxes(scorer, base, off, {}).empty());
}

TEST(ThinBoxes, SearchOptionsAndCheck) {
  ProposalOptions base;
  base.mirror_splits = 3000;
  base.large_boxes = 100;
  ThinBoxOptions options;
  options.count = 77;
  const ProposalOptions o = ThinBoxSearchOptions(base, options);
  EXPECT_EQ(o.max_boxes, 77);
  EXPECT_FLOAT_EQ(o.min_aspect_ratio, options.min_aspect_ratio);
  EXPECT_FLOAT_EQ(o.max_aspect_ratio, options.max_aspect_ratio);
  EXPECT_FLOAT_EQ(o.alpha, options.alpha);
  EXPECT_TRUE(o.wide_only);
  EXPECT_EQ(o.mirror_splits, 0);
  EXPECT_EQ(o.large_boxes, 0);
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.max_aspect_ratio = 5;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("thin_boxes.max_aspect_ratio"), std::string::npos) << why;
  options = ThinBoxOptions();
  options.count = -1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("thin_boxes.count"), std::string::npos) << why;
  options = ThinBoxOptions();
  options.alpha = 1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("thin_boxes.alpha"), std::string::npos) << why;
}

// The size limits read the least aspect ratio and the orientation.
TEST(WithinSizeLimits, ReadTheLeastAspectRatioAndWideOnly) {
  ProposalOptions o;
  o.min_aspect_ratio = 6;
  o.max_aspect_ratio = 12;
  EXPECT_TRUE(WithinSizeLimits(80, 10, o, 1));
  EXPECT_TRUE(WithinSizeLimits(10, 80, o, 1));
  EXPECT_FALSE(WithinSizeLimits(50, 10, o, 1));
  EXPECT_FALSE(WithinSizeLimits(130, 10, o, 1));
  o.wide_only = true;
  EXPECT_TRUE(WithinSizeLimits(80, 10, o, 1));
  EXPECT_FALSE(WithinSizeLimits(10, 80, o, 1));
  std::string why;
  o.min_aspect_ratio = 13;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("proposals.min_aspect_ratio"), std::string::npos) << why;
}

}  // namespace
}  // namespace org::detect
