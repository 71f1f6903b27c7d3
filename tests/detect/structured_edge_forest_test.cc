// The structured edge forest: its features, training, file and inference
// (ours against OpenCV's reader of the same file).

#include "detect/structured_edge_forest.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/structured_edge_detection.hpp>

#include "core/error.h"
#include "detect/edge_map.h"
#include "detect/structured_edge_features.h"
#include "detect/structured_edge_trainer.h"
#include "detect/structured_edges.h"
#include "tests/support/test_dir.h"

namespace org::detect {
namespace {

// A frame of `size` with a fine, high-contrast texture everywhere (the
// "floor": one region) and a flat grey-blue rectangle on it (the object).
EdgeTrainingFrame TexturedFrameWithObject(cv::Size size, cv::Rect object, uint64_t seed) {
  cv::Mat bgr(size, CV_8UC3);
  cv::RNG rng(seed);
  // Tiles of random brightness, 6-10 px, with sharp grout lines.
  bgr.setTo(cv::Scalar(90, 90, 90));
  for (int y = 0; y < size.height; y += 7) {
    for (int x = 0; x < size.width; x += 7) {
      const int v = rng.uniform(60, 200);
      cv::rectangle(bgr, cv::Rect(x, y, 6, 6), cv::Scalar(v, v, v), cv::FILLED);
    }
  }
  cv::rectangle(bgr, object, cv::Scalar(170, 120, 60), cv::FILLED);
  cv::Mat segments(size, CV_32S, cv::Scalar(1));
  segments(object).setTo(2);
  return {ToForestInput(bgr), segments};
}

cv::Rect ObjectOf(int i, cv::Size size) {
  cv::RNG rng(100 + i);
  const int w = rng.uniform(20, 40), h = rng.uniform(20, 40);
  return cv::Rect(rng.uniform(10, size.width - w - 10), rng.uniform(10, size.height - h - 10), w, h);
}

StructuredEdgeTrainOptions SmallForestOptions() {
  StructuredEdgeTrainOptions o;
  o.forest.trees = 2;
  o.forest.trees_to_evaluate = 2;
  o.positives_per_frame = 80;
  o.negatives_per_frame = 80;
  o.min_child = 4;
  o.seed = 5;
  return o;
}

// Trained once for the suite: 24 frames of 96x96.
const StructuredEdgeForest& TrainedForest() {
  static const StructuredEdgeForest forest = [] {
    std::vector<EdgeTrainingFrame> frames;
    const cv::Size size(96, 96);
    for (int i = 0; i < 24; ++i) frames.push_back(TexturedFrameWithObject(size, ObjectOf(i, size), i));
    ProgressOptions quiet;
    quiet.quiet = true;
    return TrainStructuredEdgeForest(frames, SmallForestOptions(), nullptr, quiet);
  }();
  return forest;
}

// Mean of `e` over the mask's pixels.
double MeanOver(const cv::Mat& e, const cv::Mat& mask) { return cv::mean(e, mask)[0]; }

TEST(StructuredEdgeFeatures, ChannelsOfAStepEdge) {
  // Left half black, right half white: the magnitude channels peak at the
  // step; Luv's L is low left, high right; nothing moves on the flat parts.
  cv::Mat bgr(64, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  bgr.colRange(32, 64).setTo(cv::Scalar(255, 255, 255));
  StructuredEdgeOptions o;
  const EdgeChannels ch = ComputeEdgeChannels(ToForestInput(bgr), o);
  const int pad = o.Padding() / o.shrink;
  ASSERT_EQ(ch.regular.channels(), 13);
  ASSERT_EQ(ch.regular.rows, (64 + 2 * o.Padding()) / o.shrink);
  std::vector<cv::Mat> planes;
  cv::split(ch.regular, planes);
  const int row = pad + 16;
  const float l_left = planes[0].at<float>(row, pad + 4), l_right = planes[0].at<float>(row, pad + 28);
  EXPECT_LT(l_left, 0.05f);
  EXPECT_GT(l_right, 0.3f);
  const float m_edge = planes[3].at<float>(row, pad + 16), m_flat = planes[3].at<float>(row, pad + 4);
  EXPECT_GT(m_edge, 0.3f);
  EXPECT_LT(m_flat, 0.05f);
  // A vertical step has a horizontal gradient: orientation bin 0 of 4 holds its magnitude.
  float best = 0.f;
  int best_bin = -1;
  for (int b = 0; b < 4; ++b) {
    if (planes[4 + b].at<float>(row, pad + 16) > best) best = planes[4 + b].at<float>(row, pad + 16), best_bin = b;
  }
  EXPECT_EQ(best_bin, 0);
}

TEST(StructuredEdgeFeatures, OwnChannelsEqualOpenCvs) {
  // Natural-ish content: a textured frame with an object, at even and odd sizes.
  for (const cv::Size size : {cv::Size(96, 64), cv::Size(131, 77)}) {
    const EdgeTrainingFrame frame = TexturedFrameWithObject(size, cv::Rect(20, 15, 40, 30), 3);
    StructuredEdgeOptions o;
    const EdgeChannels ours = ComputeEdgeChannels(frame.rgb, o);
    const EdgeChannels reference = ComputeEdgeChannels(frame.rgb, o, /*opencv_reference=*/true);
    ASSERT_EQ(ours.regular.size(), reference.regular.size()) << size;
    ASSERT_EQ(ours.regular.type(), reference.regular.type());
    EXPECT_LT(cv::norm(ours.regular, reference.regular, cv::NORM_INF), 1e-4) << size;
    EXPECT_LT(cv::norm(ours.self_similarity, reference.self_similarity, cv::NORM_INF), 1e-4) << size;
  }
}

TEST(StructuredEdgeFeatures, FeatureIdsFollowTheColumnMajorLayout) {
  StructuredEdgeOptions o;
  const int s = o.FeatureSide(), c = o.Channels();
  EdgeChannels ch;
  ch.regular.create(40, 30, CV_32FC(c));
  ch.self_similarity.create(40, 30, CV_32FC(c));
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 30; ++x) {
      for (int z = 0; z < c; ++z) {
        ch.regular.ptr<float>(y)[x * c + z] = static_cast<float>(z * 10000 + y * 100 + x);
        ch.self_similarity.ptr<float>(y)[x * c + z] = static_cast<float>(z * 10000 + y * 100 + x);
      }
    }
  }
  const PatchFeatureIndex index(o, 30);
  // id = z s^2 + column s + row.
  const int z = 5, row = 3, col = 11;
  EXPECT_FLOAT_EQ(index.Value(ch, 2, 4, z * s * s + col * s + row), z * 10000 + (2 + row) * 100 + (4 + col));
  // The first self-similarity feature: cells 0 and 1 of channel 0, both at
  // column pos[0] = 1, rows pos[0] = 1 and pos[1] = 4: a difference of -300.
  EXPECT_FLOAT_EQ(index.Value(ch, 0, 0, o.NumRegularFeatures()), -300.f);
  EXPECT_EQ(o.NumFeatures(), 13 * 256 + 13 * 300);
}

TEST(StructuredEdgeFeatures, TriangleFilterKeepsTheMeanAndSpreads) {
  cv::Mat impulse(21, 21, CV_32F, cv::Scalar(0));
  impulse.at<float>(10, 10) = 1.f;
  for (int r : {1, 2, 4}) {
    const cv::Mat out = TriangleSmooth(impulse, r);
    EXPECT_NEAR(cv::sum(out)[0], 1.0, 1e-5) << r;
    EXPECT_GT(out.at<float>(10, 10 + r), 0.f) << r;
    EXPECT_EQ(out.at<float>(10, 10 + r + 1), 0.f) << r;
  }
}

TEST(SegmentBoundaries, MarksBothSidesOfEveryChange) {
  cv::Mat seg(6, 6, CV_32S, cv::Scalar(1));
  seg(cv::Rect(3, 0, 3, 6)).setTo(2);
  const cv::Mat b = SegmentBoundaries(seg);
  EXPECT_EQ(cv::countNonZero(b), 12);
  EXPECT_EQ(b.at<uint8_t>(2, 2), 255);
  EXPECT_EQ(b.at<uint8_t>(2, 3), 255);
  EXPECT_EQ(b.at<uint8_t>(2, 1), 0);
}

TEST(StructuredEdgeTrainer, FindsObjectOutlinesAndIgnoresTheTextureItsLabelsCallFloor) {
  const StructuredEdgeForest& forest = TrainedForest();
  ASSERT_EQ(forest.trees.size(), 2u);
  EXPECT_GT(forest.TotalLeaves(), 20u);
  const cv::Size size(128, 128);
  const cv::Rect object(40, 36, 44, 50);
  const EdgeTrainingFrame test = TexturedFrameWithObject(size, object, 999);  // unseen texture
  const cv::Mat e = forest.PredictDense(test.rgb);
  cv::Mat outline(size, CV_8U, cv::Scalar(0)), far(size, CV_8U, cv::Scalar(0));
  cv::rectangle(outline, object, cv::Scalar(255), 2);
  far.setTo(255);
  cv::rectangle(far, cv::Rect(object.x - 8, object.y - 8, object.width + 16, object.height + 16), cv::Scalar(0), cv::FILLED);
  far(cv::Rect(0, 0, size.width, 10)).setTo(0);  // the image border
  const double on_outline = MeanOver(e, outline), on_texture = MeanOver(e, far);
  EXPECT_GT(on_outline, 4.0 * on_texture) << "outline " << on_outline << ", texture " << on_texture;
  // The gradient edges cannot tell them apart: the texture's grout is as strong.
  const EdgeMap g = CreateEdgeDetector({})->Detect([&] {
    cv::Mat bgr;
    test.rgb.convertTo(bgr, CV_8U, 255.0);
    cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
    return bgr;
  }());
  cv::Mat g_dense;
  cv::dilate(g.strength, g_dense, cv::Mat());
  EXPECT_LT(MeanOver(g_dense, outline), 4.0 * MeanOver(g_dense, far));
}

TEST(StructuredEdgeTrainer, SameForestFromTheSameSeed) {
  std::vector<EdgeTrainingFrame> frames;
  for (int i = 0; i < 4; ++i) frames.push_back(TexturedFrameWithObject({64, 64}, cv::Rect(16, 16, 24, 20), i));
  ProgressOptions quiet;
  quiet.quiet = true;
  const StructuredEdgeForest a = TrainStructuredEdgeForest(frames, SmallForestOptions(), nullptr, quiet);
  const StructuredEdgeForest b = TrainStructuredEdgeForest(frames, SmallForestOptions(), nullptr, quiet);
  ASSERT_EQ(a.trees.size(), b.trees.size());
  for (size_t t = 0; t < a.trees.size(); ++t) {
    EXPECT_EQ(a.trees[t].child, b.trees[t].child);
    EXPECT_EQ(a.trees[t].feature, b.trees[t].feature);
    EXPECT_EQ(a.trees[t].boundary, b.trees[t].boundary);
  }
}

TEST(StructuredEdgeForestFile, RoundTripPredictsTheSame) {
  org::testing::TestDir dir;
  const StructuredEdgeForest& forest = TrainedForest();
  const EdgeTrainingFrame test = TexturedFrameWithObject({100, 80}, cv::Rect(30, 20, 30, 30), 77);
  for (const char* name : {"edges.yml", "edges.yml.gz"}) {
    const auto path = dir.path() / name;
    forest.Save(path);
    const StructuredEdgeForest back = StructuredEdgeForest::Load(path);
    ASSERT_EQ(back.trees.size(), forest.trees.size()) << name;
    for (size_t t = 0; t < forest.trees.size(); ++t) {
      ASSERT_EQ(back.trees[t].size(), forest.trees[t].size());
      EXPECT_EQ(back.trees[t].child, forest.trees[t].child);
      EXPECT_EQ(back.trees[t].threshold, forest.trees[t].threshold);
      EXPECT_EQ(back.trees[t].boundary, forest.trees[t].boundary);
    }
    const cv::Mat a = forest.PredictDense(test.rgb), b = back.PredictDense(test.rgb);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << name;
  }
}

TEST(StructuredEdgeForestFile, OpenCvReadsOurModelAndAgrees) {
  org::testing::TestDir dir;
  const StructuredEdgeForest& forest = TrainedForest();
  const auto path = dir.path() / "edges.yml.gz";
  forest.Save(path);
  const cv::Ptr<cv::ximgproc::StructuredEdgeDetection> opencv =
      cv::ximgproc::createStructuredEdgeDetection(path.string());
  for (const cv::Size size : {cv::Size(96, 96), cv::Size(131, 77)}) {
    const EdgeTrainingFrame test = TexturedFrameWithObject(size, cv::Rect(30, 20, 30, 30), 31);
    cv::Mat theirs;
    opencv->detectEdges(test.rgb, theirs);
    const cv::Mat ours = forest.PredictDense(test.rgb, /*opencv_channels=*/true);
    ASSERT_EQ(theirs.size(), ours.size());
    EXPECT_GT(cv::norm(ours, cv::NORM_INF), 0.1);
    EXPECT_LT(cv::norm(ours, theirs, cv::NORM_INF), 1e-5) << size;
    // With the project's own channels: the same up to rare splits that float rounding flips.
    const cv::Mat fast = forest.PredictDense(test.rgb);
    EXPECT_LT(cv::norm(fast, theirs, cv::NORM_L1) / cv::norm(theirs, cv::NORM_L1), 1e-3) << size;
  }
}

TEST(StructuredEdgeDetector, BorderVoteMarginIsAPatchInWholeTreeCycles) {
  StructuredEdgeOptions o;  // stride 2, inner patch 16
  o.trees_to_evaluate = 4;  // a cycle of 8 locations: 16 px
  EXPECT_EQ(BorderVoteMargin(o), 16);
  o.trees_to_evaluate = 2;  // 8 px: two cycles
  EXPECT_EQ(BorderVoteMargin(o), 16);
  o.trees_to_evaluate = 3;  // 12 px: two cycles
  EXPECT_EQ(BorderVoteMargin(o), 24);
}

// An object cut by the bottom and left borders keeps its outline to the
// border with the padded sides; OpenCV's borders fade it; the top border
// (not padded) and the interior are the same either way.
TEST(StructuredEdgeDetector, PaddedBordersGetAllTheirVotes) {
  org::testing::TestDir dir;
  const auto path = dir.path() / "edges.yml.gz";
  TrainedForest().Save(path);
  const cv::Size size(128, 160);
  const cv::Rect object(0, 64, 44, 96);  // leaves the image at the bottom and the left
  const EdgeTrainingFrame frame = TexturedFrameWithObject(size, object, 4242);
  cv::Mat bgr;
  frame.rgb.convertTo(bgr, CV_8U, 255.0);
  cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
  StructuredEdgeDetectorOptions full, faded;
  faded.borders = ForestBorders::None();
  const EdgeMap a = StructuredEdgeDetector(path.string(), full).Detect(bgr);
  const EdgeMap b = StructuredEdgeDetector(path.string(), faded).Detect(bgr);
  // The object's right side (x = 43/44) and top side (y = 63/64): the
  // strongest response per row (column) near the side.
  auto side_rows = [](const cv::Mat& e, int r0, int r1) {
    double m = 0;
    for (int r = r0; r < r1; ++r) {
      double v;
      cv::minMaxLoc(e(cv::Rect(41, r, 6, 1)), nullptr, &v);
      m += v;
    }
    return m / (r1 - r0);
  };
  auto side_cols = [](const cv::Mat& e, int c0, int c1) {
    double m = 0;
    for (int c = c0; c < c1; ++c) {
      double v;
      cv::minMaxLoc(e(cv::Rect(c, 61, 1, 6)), nullptr, &v);
      m += v;
    }
    return m / (c1 - c0);
  };
  const double middle = side_rows(a.strength, 80, 112);
  ASSERT_GT(middle, 0.05);
  EXPECT_EQ(side_rows(b.strength, 80, 112), middle);  // the interior is unchanged
  // The last rows before the bottom border (edge groups skip the border pixel itself).
  EXPECT_GT(side_rows(a.strength, 152, 159), 0.6 * middle);
  EXPECT_LT(side_rows(b.strength, 152, 159), 0.4 * middle);
  const double top_side = side_cols(a.strength, 24, 40);
  ASSERT_GT(top_side, 0.05);
  EXPECT_GT(side_cols(a.strength, 1, 8), 0.6 * top_side);
  EXPECT_LT(side_cols(b.strength, 1, 8), 0.4 * top_side);
  // Far from the padded borders everything is the same, the top border included.
  const cv::Rect away(40, 0, size.width - 80, size.height - 40);
  EXPECT_EQ(cv::norm(a.strength(away), b.strength(away), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.orientation(away), b.orientation(away), cv::NORM_INF), 0.0);
}

TEST(StructuredEdgeForestFile, BadFilesNameTheProblem) {
  org::testing::TestDir dir;
  const auto missing = dir.path() / "none.yml.gz";
  try {
    StructuredEdgeForest::Load(missing);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none.yml.gz"), std::string::npos) << e.what();
  }
  const auto bad = dir.path() / "bad.yml";
  {
    cv::FileStorage f(bad.string(), cv::FileStorage::WRITE);
    f << "options" << "{" << "stride" << 2 << "}";
  }
  try {
    StructuredEdgeForest::Load(bad);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("shrinkNumber"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace org::detect
