#include "detect/mirror_splits.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "detect/edge_map.h"
#include "detect/probability_map.h"
#include "tests/support/best_iou.h"

namespace org::detect {
namespace {

// An obstacle standing on a mirror: the obstacle and its reflection are one
// block of the same colour (no edge at the contact line), on a mildly
// textured floor.
const cv::Rect kObstacle(100, 50, 60, 30);
const cv::Rect kReflection(100, 80, 60, 30);

cv::Mat ObstacleOnMirror() {
  cv::Mat image(180, 320, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(image, cv::RNG::NORMAL, cv::Scalar(120, 120, 120), cv::Scalar(5, 5, 5));
  cv::rectangle(image, kObstacle | kReflection, cv::Scalar(30, 30, 220), cv::FILLED);
  return image;
}

using org::testing::BestIoU;

TEST(MirrorSplits, ProposeTheObstacleAboveItsReflection) {
  const EdgeMap edges = CreateEdgeDetector({})->Detect(ObstacleOnMirror());
  ProposalOptions options;
  options.max_boxes = 10;  // the few best: the union is among them, the obstacle's own box not
  const std::vector<BoxProposal> plain = ProposeBoxes(edges, options);
  // EdgeBoxes sees one object: the union, not the obstacle.
  EXPECT_GE(BestIoU(plain, kObstacle | kReflection), 0.85);
  EXPECT_LT(BestIoU(plain, kObstacle), 0.7);

  options.mirror_splits = 10;
  const std::vector<BoxProposal> split = ProposeBoxes(edges, options);
  EXPECT_GE(BestIoU(split, kObstacle), 0.85);
  // The splits come on top of the proposals, which all stay.
  EXPECT_GT(split.size(), plain.size());
  EXPECT_LE(split.size(), plain.size() + 10);
  for (const BoxProposal& p : plain) EXPECT_GE(BestIoU(split, cv::Rect(p.box)), 0.999);
  // Best first, as every caller expects.
  for (size_t i = 1; i < split.size(); ++i) EXPECT_GE(split[i - 1].objectness, split[i].objectness) << i;
}

TEST(MirrorSplits, AddNoBoxThatAProposalAlreadyCovers) {
  const EdgeMap edges = CreateEdgeDetector({})->Detect(ObstacleOnMirror());
  ProposalOptions options;
  options.max_boxes = 300;
  const EdgeBoxScorer scorer(edges, options);
  const std::vector<BoxProposal> plain = scorer.Propose();
  const std::vector<BoxProposal> all = AddMirrorSplits(scorer, options, edges.strength.size(), plain, 300);
  // Every added box is new: none overlaps another box of the result at beta
  // or more, except the proposals NMS had already let through together.
  size_t added_count = 0;
  for (const BoxProposal& a : all) {
    const bool is_proposal = std::any_of(plain.begin(), plain.end(), [&](const BoxProposal& p) {
      return p.box == a.box && p.objectness == a.objectness;
    });
    if (is_proposal) continue;
    ++added_count;
    for (const BoxProposal& b : all) {
      if (&a == &b) continue;
      EXPECT_LT(BoxIoU(a.box, b.box), options.beta);
    }
    // The upper half of one of the proposals.
    EXPECT_TRUE(std::any_of(plain.begin(), plain.end(), [&](const BoxProposal& p) {
      return p.box.x == a.box.x && p.box.y == a.box.y && p.box.width == a.box.width &&
             a.box.height == std::max(1.f, std::round(p.box.height * 0.5f));
    }));
    // Inside the size limits, and its objectness is the scorer's.
    EXPECT_GE(a.box.area(), MinBoxArea(options, edges.strength.size()));
    EXPECT_FLOAT_EQ(a.objectness, scorer.Score(a.box));
  }
  EXPECT_GT(added_count, 0u);
  // count 0 leaves the proposals as they are.
  EXPECT_EQ(AddMirrorSplits(scorer, options, edges.strength.size(), plain, 0).size(), plain.size());
}

TEST(MirrorSplits, OptionsCheck) {
  std::string why;
  ProposalOptions p;
  p.mirror_splits = -1;
  EXPECT_FALSE(p.Check(&why));
  EXPECT_NE(why.find("mirror_splits"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
