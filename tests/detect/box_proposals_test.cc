#include "detect/box_proposals.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edgeboxes.hpp>

#include "core/error.h"
#include "detect/edge_map.h"

namespace org::detect {
namespace {

const std::vector<cv::Rect> kObjects = {{30, 40, 60, 50}, {140, 60, 40, 80}, {220, 30, 70, 45}};

// Three high-contrast rectangles on a mildly textured 320x180 background.
cv::Mat ThreeRectangles() {
  cv::Mat image(180, 320, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(image, cv::RNG::NORMAL, cv::Scalar(120, 120, 120), cv::Scalar(5, 5, 5));
  cv::rectangle(image, kObjects[0], cv::Scalar(30, 30, 220), cv::FILLED);
  cv::rectangle(image, kObjects[1], cv::Scalar(240, 240, 240), cv::FILLED);
  cv::rectangle(image, kObjects[2], cv::Scalar(20, 160, 20), cv::FILLED);
  return image;
}

float IoU(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  return inter / (a.area() + b.area() - inter);
}

float BestIoU(const std::vector<cv::Rect2f>& boxes, const cv::Rect& object, size_t top) {
  float best = 0.f;
  for (size_t i = 0; i < std::min(top, boxes.size()); ++i) best = std::max(best, IoU(boxes[i], cv::Rect2f(object)));
  return best;
}

class BoxProposals : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    edges_ = new EdgeMap(CreateEdgeDetector({})->Detect(ThreeRectangles()));
    proposals_ = new std::vector<BoxProposal>(ProposeBoxes(*edges_));
  }
  static void TearDownTestSuite() {
    delete edges_;
    delete proposals_;
  }
  static std::vector<cv::Rect2f> Boxes() {
    std::vector<cv::Rect2f> boxes;
    for (const BoxProposal& p : *proposals_) boxes.push_back(p.box);
    return boxes;
  }
  static EdgeMap* edges_;
  static std::vector<BoxProposal>* proposals_;
};
EdgeMap* BoxProposals::edges_ = nullptr;
std::vector<BoxProposal>* BoxProposals::proposals_ = nullptr;

TEST_F(BoxProposals, EachObjectIsInTheTop20) {
  ASSERT_GE(proposals_->size(), 20u);
  for (const cv::Rect& object : kObjects) EXPECT_GT(BestIoU(Boxes(), object, 20), 0.7f) << object;
}

TEST_F(BoxProposals, SizeLimitsOrderAndImageBounds) {
  const float min_area = MinBoxArea({}, cv::Size(320, 180));
  EXPECT_NEAR(min_area, 600.f * 320 * 180 / (1920 * 1080), 1e-3);
  float previous = 1e30f;
  for (const BoxProposal& p : *proposals_) {
    EXPECT_GE(p.box.area(), min_area);
    EXPECT_LE(std::max(p.box.width / p.box.height, p.box.height / p.box.width), 6.f);
    EXPECT_LE(p.objectness, previous);
    EXPECT_GE(p.objectness, 0.01f);
    previous = p.objectness;
    EXPECT_GE(p.box.x, 0.f);
    EXPECT_GE(p.box.y, 0.f);
    EXPECT_LE(p.box.x + p.box.width, 320.f);
    EXPECT_LE(p.box.y + p.box.height, 180.f);
  }
  EXPECT_LE(proposals_->size(), 10000u);
}

TEST_F(BoxProposals, Deterministic) {
  const std::vector<BoxProposal> again = ProposeBoxes(*edges_);
  ASSERT_EQ(again.size(), proposals_->size());
  for (size_t i = 0; i < again.size(); ++i) {
    EXPECT_EQ(again[i].box, (*proposals_)[i].box);
    EXPECT_EQ(again[i].objectness, (*proposals_)[i].objectness);
  }
}

// A largest box area: every box within it, the three objects (about 3000
// px of the 320x180 image) still boxed; without it, larger boxes come too.
TEST_F(BoxProposals, MaxBoxAreaKeepsTheSmallBoxesOnly) {
  ProposalOptions options;
  options.max_box_area_1080p = 4000.f * (1920.f * 1080.f) / (320.f * 180.f);  // 4000 px here
  EXPECT_NEAR(MaxBoxArea(options, cv::Size(320, 180)), 4000.f, 0.5f);
  const std::vector<BoxProposal> small = ProposeBoxes(*edges_, options);
  ASSERT_FALSE(small.empty());
  std::vector<cv::Rect2f> boxes;
  for (const BoxProposal& p : small) {
    EXPECT_LE(p.box.area(), 4000.f) << p.box;
    boxes.push_back(p.box);
  }
  for (const cv::Rect& object : kObjects) EXPECT_GT(BestIoU(boxes, object, 20), 0.8f) << object;
  size_t larger = 0;
  for (const BoxProposal& p : *proposals_) larger += p.box.area() > 4000.f;
  EXPECT_GT(larger, 0u);
  EXPECT_TRUE(std::isinf(MaxBoxArea(ProposalOptions(), cv::Size(320, 180))));
}

TEST_F(BoxProposals, NmsAndMaxBoxes) {
  for (bool tighten : {false, true}) {
    ProposalOptions options;
    options.max_boxes = 5;
    options.tighten = tighten;
    const std::vector<BoxProposal> few = ProposeBoxes(*edges_, options);
    // Tightening can bring kept boxes together; the second NMS drops those.
    if (tighten) {
      ASSERT_GE(few.size(), 3u);
      ASSERT_LE(few.size(), 5u);
    } else {
      ASSERT_EQ(few.size(), 5u);
    }
    for (size_t i = 0; i < few.size(); ++i) {
      for (size_t j = i + 1; j < few.size(); ++j) EXPECT_LE(IoU(few[i].box, few[j].box), 0.75f) << tighten;
    }
  }
}

TEST_F(BoxProposals, ScoreFavoursTheObject) {
  const EdgeBoxScorer scorer(*edges_);
  const cv::Rect2f around(26, 36, 68, 58);      // the first object with a margin
  const cv::Rect2f straddling(60, 36, 68, 58);  // cuts through it
  EXPECT_GT(scorer.Score(around), 0.05f);
  EXPECT_GT(scorer.Score(around), 2 * scorer.Score(straddling));
  EXPECT_GT(scorer.GroupCount(), 4);
}

// The batch form scores each box as the one-box form does.
TEST_F(BoxProposals, BatchScoresAreTheOneByOneScores) {
  const EdgeBoxScorer scorer(*edges_);
  std::vector<cv::Rect2f> boxes = Boxes();
  boxes.resize(std::min<size_t>(boxes.size(), 200));
  boxes.push_back(cv::Rect2f(60, 36, 68, 58));
  boxes.push_back(cv::Rect2f(5, 5, 0.2f, 0.2f));  // rounds to nothing: 0
  const std::vector<float> batch = scorer.Score(boxes);
  ASSERT_EQ(batch.size(), boxes.size());
  int positive = 0;
  for (size_t i = 0; i < boxes.size(); ++i) {
    EXPECT_EQ(batch[i], scorer.Score(boxes[i])) << boxes[i];
    positive += batch[i] > 0;
  }
  EXPECT_GT(positive, 10);
  EXPECT_EQ(batch.back(), 0.f);
}

TEST_F(BoxProposals, AgreesWithOpenCvEdgeBoxes) {
  // OpenCV's EdgeBoxes with the same parameters on the same edge map.
  const ProposalOptions o;
  cv::Ptr<cv::ximgproc::EdgeBoxes> reference = cv::ximgproc::createEdgeBoxes(
      o.alpha, o.beta, o.eta, o.min_score, o.max_boxes, o.edge_min_mag, o.edge_merge_thr, o.cluster_min_mag,
      o.max_aspect_ratio, MinBoxArea(o, cv::Size(320, 180)), o.gamma, o.kappa);
  std::vector<cv::Rect> rects;
  cv::Mat scores;
  reference->getBoundingBoxes(edges_->strength, edges_->orientation, rects, scores);
  std::vector<cv::Rect2f> theirs(rects.begin(), rects.end());
  for (const cv::Rect& object : kObjects) {
    EXPECT_GT(BestIoU(theirs, object, 20), 0.7f) << "OpenCV misses " << object;
    EXPECT_GT(BestIoU(Boxes(), object, 20), 0.7f) << "we miss " << object;
  }
  // Similar numbers of proposals (same grid, scoring and NMS).
  EXPECT_GT(proposals_->size(), rects.size() / 3);
  EXPECT_LT(proposals_->size(), rects.size() * 3);
}

// Flat red rectangles on a 320x180 floor of faint noise (`seed`).
cv::Mat RedObjectsOnAGrainyFloor(const std::vector<cv::Rect>& objects, int seed) {
  cv::Mat image(180, 320, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::NORMAL, cv::Scalar(150, 140, 150), cv::Scalar(4, 4, 4));
  for (const cv::Rect& r : objects) cv::rectangle(image, r, cv::Scalar(40, 40, 200), cv::FILLED);
  return image;
}

// Small and thin objects at the working size (a 16 x 8 px wallet, a 4 x 20 px
// stool leg, a 10 x 10 px box) on a grainy floor, few boxes, one refined:
// most of the detector's boxes are unrefined windows (refine_top 1000 of
// 3000) whose sides lie a few pixels off; tightened, they hug the objects'
// edges. With the inset, the edges (just outside a narrow object) go too.
TEST(EdgeBoxTightening, SmallAndThinObjectsGetTightBoxes) {
  const std::vector<cv::Rect> objects = {{60, 50, 16, 8}, {150, 40, 4, 20}, {230, 110, 10, 10}};
  const EdgeMap edges = CreateEdgeDetector({})->Detect(RedObjectsOnAGrainyFloor(objects, 5));
  auto boxes_of = [&](bool tighten, int inset, int refine_top) {
    ProposalOptions o;
    o.max_boxes = 30;
    o.refine_top = refine_top;
    o.tighten = tighten;
    o.tighten_inset_px = inset;
    std::vector<cv::Rect2f> boxes;
    float previous = 1e30f;
    for (const BoxProposal& p : ProposeBoxes(edges, o)) {
      boxes.push_back(p.box);
      EXPECT_LE(p.objectness, previous);  // tightening moves sides, not scores
      previous = p.objectness;
    }
    return boxes;
  };
  const std::vector<cv::Rect2f> loose = boxes_of(false, 0, 1), tight = boxes_of(true, 0, 1),
                                inset = boxes_of(true, 1, 1000);
  for (size_t i = 0; i < objects.size(); ++i) {
    const cv::Rect& object = objects[i];
    const float before = BestIoU(loose, object, loose.size());
    const float after = BestIoU(tight, object, tight.size());
    // The wallet and the leg: 0.56 -> 0.79 and 0.32 -> 0.67 (the box's best
    // window is already at its edges, 1 px outside: 0.69 both ways).
    if (i < 2) {
      EXPECT_GT(after, before + 0.1f) << object << " untightened " << before;
    }
    EXPECT_GE(after, before) << object;
    EXPECT_GE(after, 0.6f) << object;
    EXPECT_GE(BestIoU(inset, object, inset.size()), 0.8f) << object;
  }
}

// An object the image border cuts: its edges stop at the pixel next to the
// border (edge groups leave the border pixel out), and its tightened box
// still reaches the border, where the object's labelled pixels do
// (tighten_to_border; without it the side stops a pixel short).
TEST(EdgeBoxTightening, ObjectsCutByTheBorderKeepTheirBoxToIt) {
  const std::vector<cv::Rect> objects = {{100, 150, 40, 30}, {290, 60, 30, 36}, {0, 20, 24, 30}};
  const cv::Mat image = RedObjectsOnAGrainyFloor(objects, 8);
  const EdgeMap edges = CreateEdgeDetector({})->Detect(image);
  auto best_boxes = [&](bool to_border) {
    ProposalOptions o;
    o.max_boxes = 50;
    o.tighten_to_border = to_border;
    std::vector<cv::Rect2f> boxes, best;
    for (const BoxProposal& p : ProposeBoxes(edges, o)) boxes.push_back(p.box);
    for (const cv::Rect& object : objects) {
      const auto it = std::max_element(boxes.begin(), boxes.end(), [&](const cv::Rect2f& a, const cv::Rect2f& b) {
        return IoU(a, cv::Rect2f(object)) < IoU(b, cv::Rect2f(object));
      });
      best.push_back(it == boxes.end() ? cv::Rect2f() : *it);
    }
    return best;
  };
  const std::vector<cv::Rect2f> kept = best_boxes(true), short_of_it = best_boxes(false);
  for (size_t i = 0; i < objects.size(); ++i) {
    const cv::Rect& object = objects[i];
    const cv::Rect2f& best = kept[i];
    EXPECT_GE(IoU(best, cv::Rect2f(object)), 0.9f) << object << " best " << best;
    if (object.x == 0) {
      EXPECT_EQ(best.x, 0.f) << object << " best " << best;
      EXPECT_EQ(short_of_it[i].x, 1.f) << object << " without: " << short_of_it[i];
    }
    if (object.br().x == image.cols) {
      EXPECT_EQ(best.br().x, image.cols) << object << " best " << best;
    }
    if (object.br().y == image.rows) {
      EXPECT_EQ(best.br().y, image.rows) << object << " best " << best;
      EXPECT_EQ(short_of_it[i].br().y, image.rows - 1) << object << " without: " << short_of_it[i];
    }
  }
}

// A random edge map: random rectangles and lines drawn on a rendered image
// with noise, then the default edge detector (real groups and affinities).
EdgeMap RandomEdgeMap(int seed, cv::Size size = cv::Size(240, 136)) {
  cv::RNG rng(seed);
  cv::Mat image(size, CV_8UC3);
  rng.fill(image, cv::RNG::NORMAL, cv::Scalar(120, 120, 120), cv::Scalar(12, 12, 12));
  for (int i = 0; i < 12; ++i) {
    const cv::Point a(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Point b(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Scalar colour(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255));
    if (i % 3 == 0) {
      cv::line(image, a, b, colour, rng.uniform(1, 4));
    } else {
      cv::rectangle(image, cv::Rect(a, b), colour, i % 2 ? cv::FILLED : 2);
    }
  }
  return CreateEdgeDetector({})->Detect(image);
}

TEST(EdgeBoxBounds, NeverRejectAWindowTheExactScoreKeeps) {
  // Brute force: the score with a threshold (bounds and early exits) is the
  // exact score when that reaches the threshold, else 0.
  int compared = 0, kept = 0, rejected = 0;
  for (int seed = 1; seed <= 4; ++seed) {
    const EdgeMap edges = RandomEdgeMap(seed);
    ProposalOptions exact_options;
    exact_options.min_score = 0.f;  // Score(box) is then the plain objectness
    const EdgeBoxScorer scorer(edges, exact_options);
    cv::RNG rng(100 + seed);
    for (int i = 0; i < 1500; ++i) {
      const int w = rng.uniform(4, edges.strength.cols), h = rng.uniform(4, edges.strength.rows);
      const cv::Rect2f box(rng.uniform(0, edges.strength.cols - w + 1), rng.uniform(0, edges.strength.rows - h + 1),
                           w, h);
      const float exact = scorer.Score(box);
      for (float threshold : {0.01f, 0.5f * exact, exact, std::nextafter(exact, 1.f), 1.5f * exact + 0.001f,
                              rng.uniform(0.f, 0.3f)}) {
        const float with_bounds = scorer.Score(box, threshold);
        const float expected = exact >= threshold ? exact : 0.f;
        ASSERT_EQ(with_bounds, expected) << "seed " << seed << " box " << box << " threshold " << threshold;
        ++compared;
        (expected > 0 ? kept : rejected) += 1;
      }
    }
  }
  EXPECT_EQ(compared, 4 * 1500 * 6);
  EXPECT_GT(kept, 1000);      // both outcomes exercised
  EXPECT_GT(rejected, 1000);
}

TEST(EdgeBoxRankPruning, SameBoxesAsScreeningEveryWindow) {
  int pruned = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    const EdgeMap edges = RandomEdgeMap(seed, cv::Size(320, 180));
    for (int max_boxes : {20, 200, 1000, 10000}) {
      ProposalOptions options;
      options.max_boxes = max_boxes;
      options.refine_top = 100;
      options.refine_best_direction = seed == 2;       // the options of issue 14/15 keep it exact
      options.refine_at_least_max_boxes = seed == 3;
      ProposalOptions reference_options = options;
      reference_options.rank_pruning = false;
      ProposalStats stats, reference_stats;
      const std::vector<BoxProposal> fast = EdgeBoxScorer(edges, options).Propose(&stats);
      const std::vector<BoxProposal> reference = EdgeBoxScorer(edges, reference_options).Propose(&reference_stats);
      ASSERT_EQ(fast.size(), reference.size()) << "seed " << seed << " max_boxes " << max_boxes;
      for (size_t i = 0; i < fast.size(); ++i) {
        ASSERT_EQ(fast[i].box, reference[i].box) << "seed " << seed << " max_boxes " << max_boxes << " box " << i;
        ASSERT_EQ(fast[i].objectness, reference[i].objectness);
      }
      EXPECT_FLOAT_EQ(reference_stats.threshold, options.min_score);
      if (stats.threshold > options.min_score && !stats.retried) {
        ++pruned;
        EXPECT_LT(stats.scored, reference_stats.scored);
      }
    }
  }
  EXPECT_GE(pruned, 3);  // the pruning did take effect
}

// Issue 14/15: a large flat square (its outline four straight edges) on a
// textured floor of short fragments, at the detector's working size (640 x
// 360) and number of boxes (3000). A sliding window whose side crosses the
// outline cuts a group of a straight side and loses the whole side (the
// groups along it follow at affinity ~1): of the windows near the square
// only one holding it all scores. Refined the original way its top side
// moves out first, into the texture, and stays at a box of IoU 0.58; or it
// ranks below the 1000 windows refined. The square's own box scores in the
// top 1000 all the same.
EdgeMap SquareOnTexture(const cv::Rect& square, int fragments, float texture_strength) {
  const cv::Size size(640, 360);
  cv::Mat strength(size, CV_32F, cv::Scalar(0)), orientation(size, CV_32F, cv::Scalar(0));
  auto put = [&](int x, int y, float s, float o) {
    if (x < 1 || y < 1 || x >= size.width - 1 || y >= size.height - 1) return;
    strength.at<float>(y, x) = s;
    orientation.at<float>(y, x) = o;
  };
  cv::RNG rng(14);
  // Straight fragments of 3-7 px, their normal at random in [0, pi).
  for (int i = 0; i < fragments; ++i) {
    const float o = rng.uniform(0.f, static_cast<float>(CV_PI));
    const float dx = -std::sin(o), dy = std::cos(o);  // along the fragment
    const int x = rng.uniform(0, size.width), y = rng.uniform(0, size.height), length = rng.uniform(3, 8);
    for (int k = 0; k < length; ++k) {
      put(x + static_cast<int>(std::lround(k * dx)), y + static_cast<int>(std::lround(k * dy)), texture_strength, o);
    }
  }
  // The square's flat faces: no texture on it or within 3 px.
  strength(cv::Rect(square.x - 3, square.y - 3, square.width + 6, square.height + 6)).setTo(0);
  const float horizontal = static_cast<float>(CV_PI / 2), vertical = 0.f;
  for (int x = square.x; x < square.br().x; ++x) {
    put(x, square.y, 0.6f, horizontal);
    put(x, square.br().y - 1, 0.6f, horizontal);
  }
  for (int y = square.y; y < square.br().y; ++y) {
    put(square.x, y, 0.6f, vertical);
    put(square.br().x - 1, y, 0.6f, vertical);
  }
  return {strength, orientation, {}};
}

TEST(EdgeBoxRefinement, LargeStraightSidedObjectGetsItsBox) {
  const cv::Rect square(260, 100, 120, 110);
  // {fragments, strength}: the square's windows refined into the texture;
  // ranked below the refined ones as well.
  for (const auto& [fragments, texture_strength] : std::vector<std::pair<int, float>>{{1500, 0.4f}, {1200, 0.5f}}) {
    const EdgeMap edges = SquareOnTexture(square, fragments, texture_strength);
    auto options = [](bool fixed) {
      ProposalOptions o;
      o.max_boxes = 3000;  // the detector's
      o.refine_at_least_max_boxes = fixed;
      o.refine_best_direction = fixed;
      return o;
    };
    auto best_iou = [&](bool fixed) {
      std::vector<cv::Rect2f> boxes;
      for (const BoxProposal& p : ProposeBoxes(edges, options(fixed))) boxes.push_back(p.box);
      return BestIoU(boxes, square, 1000);
    };
    const EdgeBoxScorer scorer(edges, options(false));
    const std::vector<BoxProposal> before = scorer.Propose();
    ASSERT_GT(before.size(), 1000u);
    // A box 1 px outside the outline would be among the best 1000.
    const float own = scorer.Score(cv::Rect2f(square.x - 1, square.y - 1, square.width + 2, square.height + 2));
    EXPECT_GT(own, before[999].objectness) << fragments;
    EXPECT_LT(best_iou(false), 0.7f) << fragments;  // the behaviour before: no box
    EXPECT_GE(best_iou(true), 0.9f) << fragments;
  }
}

// The large-box search: among many small closed outlines (clutter) a large
// flat square's box ranks below the best max_boxes, since the objectness
// divides the outline's magnitude by the perimeter^kappa; the second search
// among boxes of at least large_min_side of the image's shorter side keeps
// it, and adds only large boxes that no proposal covers.
EdgeMap SquareAmongClutter(const cv::Rect& square, int clutter) {
  const cv::Size size(640, 360);
  cv::Mat strength(size, CV_32F, cv::Scalar(0)), orientation(size, CV_32F, cv::Scalar(0));
  auto outline = [&](const cv::Rect& r, float s) {
    for (int x = r.x; x < r.br().x; ++x) {
      for (int y : {r.y, r.br().y - 1}) {
        strength.at<float>(y, x) = s;
        orientation.at<float>(y, x) = static_cast<float>(CV_PI / 2);
      }
    }
    for (int y = r.y; y < r.br().y; ++y) {
      for (int x : {r.x, r.br().x - 1}) {
        strength.at<float>(y, x) = s;
        orientation.at<float>(y, x) = 0.f;
      }
    }
  };
  cv::RNG rng(15);
  const cv::Rect keep_out(square.x - 20, square.y - 20, square.width + 40, square.height + 40);
  for (int placed = 0; placed < clutter;) {
    const cv::Rect r(rng.uniform(2, size.width - 16), rng.uniform(2, size.height - 16), 12, 12);
    if ((r & keep_out).area() > 0) continue;
    outline(r, 0.6f);
    ++placed;
  }
  outline(square, 0.6f);
  return {strength, orientation, {}};
}

TEST(EdgeBoxLargeBoxes, LargeFlatObjectGetsItsBoxOnTopOfMaxBoxes) {
  const cv::Rect square(260, 100, 120, 110);
  const EdgeMap edges = SquareAmongClutter(square, 60);
  ProposalOptions options;
  options.max_boxes = 60;
  std::vector<cv::Rect2f> before;
  for (const BoxProposal& p : ProposeBoxes(edges, options)) before.push_back(p.box);
  ASSERT_GE(before.size(), 40u);  // tightening and its NMS may return a few fewer
  EXPECT_LT(BestIoU(before, square, before.size()), 0.7f);
  options.large_boxes = 60;
  const EdgeBoxScorer scorer(edges, options);
  ProposalStats stats;
  const std::vector<BoxProposal> after = scorer.Propose(&stats);
  std::vector<cv::Rect2f> boxes;
  for (const BoxProposal& p : after) boxes.push_back(p.box);
  EXPECT_GE(BestIoU(boxes, square, boxes.size()), 0.9f);
  EXPECT_GT(stats.large_added, 0u);
  EXPECT_LE(stats.large_added, 60u);
  EXPECT_EQ(after.size(), before.size() + stats.large_added);
  for (size_t i = 1; i < after.size(); ++i) EXPECT_GE(after[i - 1].objectness, after[i].objectness);
  // Every added box is large: sides >= large_min_side x 360 px.
  const ProposalOptions large = LargeBoxSearchOptions(options, cv::Size(640, 360));
  EXPECT_NEAR(MinBoxArea(large, cv::Size(640, 360)), 54.f * 54.f, 1.f);
  EXPECT_EQ(large.max_boxes, 60);
  size_t new_boxes = 0;
  for (const cv::Rect2f& b : boxes) {
    if (std::find(before.begin(), before.end(), b) != before.end()) continue;
    ++new_boxes;
    EXPECT_GE(b.area(), 54.f * 54.f - 1.f);
  }
  EXPECT_EQ(new_boxes, stats.large_added);
}

TEST(BoxProposalOptions, Check) {
  ProposalOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.alpha = 1.5f;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("alpha"), std::string::npos);
  options.alpha = 0.65f;
  options.large_min_side = 0.f;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("large_min_side"), std::string::npos);
  options.large_min_side = 0.15f;
  options.max_box_area_1080p = 100.f;  // below min_box_area_1080p
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("max_box_area_1080p"), std::string::npos);
  EdgeMap edges{cv::Mat(50, 50, CV_32F, cv::Scalar(0)), cv::Mat(50, 50, CV_32F, cv::Scalar(0)), {}};
  EXPECT_THROW(ProposeBoxes(edges, options), UsageError);
  EXPECT_TRUE(ProposeBoxes(edges).empty());
}

}  // namespace
}  // namespace org::detect
