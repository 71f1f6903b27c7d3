#include "detect/detect_runner.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

namespace org::detect {
namespace {

// A proposal seen at a working width of 640 in a 1920 x 1080 image (scale 3).
ScoredBox Proposal(int x, int y, int w, int h, float objectness, float score) {
  ScoredBox b;
  b.work_box = cv::Rect(x, y, w, h);
  b.box = cv::Rect2f(3.0f * x, 3.0f * y, 3.0f * w, 3.0f * h);
  b.objectness = objectness;
  b.score = score;
  return b;
}

std::vector<std::vector<double>> ParseRows(const std::string& csv, std::string* header) {
  std::istringstream in(csv);
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

TEST(ProposalsCsv, EdgeBoxesOrderIsBestObjectnessFirstInFullImagePixels) {
  FrameResult result;
  // In decreasing forest score, as the detector leaves them; objectness in another order.
  result.boxes = {Proposal(10, 20, 30, 40, 0.2f, 0.9f), Proposal(600, 300, 60, 80, 0.7f, 0.5f),
                  Proposal(100, 100, 20, 20, 0.5f, 0.3f)};
  ScoredBox extra = Proposal(0, 0, 5, 5, 0.9f, 0.95f);
  extra.extra_index = 0;  // a caller's box, not a proposal
  result.boxes.insert(result.boxes.begin(), extra);
  std::string header;
  const auto rows = ParseRows(ProposalsCsv(result, cv::Size(1920, 1080), {ProposalOrder::kEdgeBoxes}), &header);
  EXPECT_EQ(header, "x,y,w,h,objectness");
  ASSERT_EQ(rows.size(), 3u);
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 5u);
    if (i > 0) {
      EXPECT_GE(rows[i - 1][4], rows[i][4]);
    }
    EXPECT_GE(rows[i][0], 0);
    EXPECT_GE(rows[i][1], 0);
    EXPECT_LE(rows[i][0] + rows[i][2], 1920 + 1e-6);
    EXPECT_LE(rows[i][1] + rows[i][3], 1080 + 1e-6);
  }
  // Full-image pixels, not working pixels; the box over the right and bottom edge is clipped.
  EXPECT_DOUBLE_EQ(rows[0][0], 1800);
  EXPECT_DOUBLE_EQ(rows[0][1], 900);
  EXPECT_DOUBLE_EQ(rows[0][2], 120);
  EXPECT_DOUBLE_EQ(rows[0][3], 180);
  EXPECT_NEAR(rows[0][4], 0.7, 1e-6);
  EXPECT_DOUBLE_EQ(rows[1][0], 300);
  EXPECT_DOUBLE_EQ(rows[1][2], 60);
  EXPECT_DOUBLE_EQ(rows[2][0], 30);
  EXPECT_DOUBLE_EQ(rows[2][3], 120);
}

// The detector order: the detector's score (the forest's predicted IoU with
// an obstacle) ranks the boxes and is the objectness column, ties kept in
// the detector's order; the caller's extra box stays out.
TEST(ProposalsCsv, DetectorOrderRanksByTheForestScore) {
  FrameResult result;
  result.boxes = {Proposal(10, 20, 30, 40, 0.2f, 0.5f), Proposal(600, 300, 60, 80, 0.7f, 0.1f),
                  Proposal(100, 100, 20, 20, 0.5f, 0.9f), Proposal(200, 50, 10, 10, 0.9f, 0.5f)};
  ScoredBox extra = Proposal(0, 0, 5, 5, 0.9f, 0.95f);
  extra.extra_index = 0;
  result.boxes.push_back(extra);
  std::string header;
  const auto rows = ParseRows(ProposalsCsv(result, cv::Size(1920, 1080), {ProposalOrder::kDetectorScore}), &header);
  EXPECT_EQ(header, "x,y,w,h,objectness");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_DOUBLE_EQ(rows[0][0], 300);  // score 0.9
  EXPECT_NEAR(rows[0][4], 0.9, 1e-6);
  EXPECT_DOUBLE_EQ(rows[1][0], 30);   // score 0.5, first of the tie
  EXPECT_DOUBLE_EQ(rows[2][0], 600);  // score 0.5, objectness 0.9 does not reorder the tie
  EXPECT_NEAR(rows[2][4], 0.5, 1e-6);
  EXPECT_DOUBLE_EQ(rows[3][0], 1800);  // score 0.1, clipped to the image
  EXPECT_DOUBLE_EQ(rows[3][2], 120);
  EXPECT_NEAR(rows[3][4], 0.1, 1e-6);
}

// The default order fuses the two: here the detector's second box is
// EdgeBoxes' last and EdgeBoxes' first is the detector's third. With a
// small k the ranks weigh heavily: 1/(1 + r_d) + 2/(1 + r_e) puts the
// EdgeBoxes favourite first; with the default k (400) and w (0.2) the
// detector's order holds for so few boxes.
TEST(ProposalsCsv, FusedOrderMixesTheDetectorsAndEdgeBoxesRanks) {
  FrameResult result;
  result.boxes = {Proposal(10, 20, 30, 40, 0.5f, 0.9f), Proposal(600, 300, 60, 80, 0.1f, 0.8f),
                  Proposal(100, 100, 20, 20, 0.9f, 0.3f)};
  std::string header;
  ProposalRankingOptions strong;
  strong.fusion_k = 1.f;
  strong.fusion_edgeboxes_weight = 2.f;
  const auto rows = ParseRows(ProposalsCsv(result, cv::Size(1920, 1080), strong), &header);
  ASSERT_EQ(rows.size(), 3u);
  // v * k / (1 + w): (1/3 + 2/1) / 3, (1/1 + 2/2) / 3, (1/2 + 2/3) / 3.
  EXPECT_DOUBLE_EQ(rows[0][0], 300);
  EXPECT_NEAR(rows[0][4], (1.0 / 3 + 2.0) / 3, 1e-6);
  EXPECT_DOUBLE_EQ(rows[1][0], 30);
  EXPECT_NEAR(rows[1][4], 2.0 / 3, 1e-6);
  EXPECT_DOUBLE_EQ(rows[2][0], 1800);
  EXPECT_NEAR(rows[2][4], (0.5 + 2.0 / 3) / 3, 1e-6);
  const auto defaults = ParseRows(ProposalsCsv(result, cv::Size(1920, 1080)), &header);
  ASSERT_EQ(defaults.size(), 3u);
  EXPECT_DOUBLE_EQ(defaults[0][0], 30);  // first in the detector's order and second in EdgeBoxes'
  EXPECT_NEAR(defaults[0][4], (1.0 / 400 + 0.2 / 401) * 400 / 1.2, 1e-6);
  EXPECT_DOUBLE_EQ(defaults[1][0], 1800);  // 1/401 + 0.2/402 beats 1/402 + 0.2/400
  EXPECT_DOUBLE_EQ(defaults[2][0], 300);
}

// A relocalised box has no EdgeBoxes rank: in the fused order it keeps only
// its detector term (a move the detector lists first falls behind the box
// EdgeBoxes lists first).
TEST(ProposalsCsv, FusedOrderGivesRelocalisedBoxesTheirDetectorTermOnly) {
  FrameResult result;
  ScoredBox move = Proposal(11, 20, 29, 40, 0.3f, 0.95f);
  move.relocalised = true;
  result.boxes = {Proposal(10, 20, 30, 40, 0.2f, 0.9f), move, Proposal(100, 100, 20, 20, 0.5f, 0.2f)};
  std::string header;
  ProposalRankingOptions o;
  o.relocalised_weight = 1.f;
  o.fusion_k = 1.f;
  o.fusion_edgeboxes_weight = 1.f;
  const auto rows = ParseRows(ProposalsCsv(result, cv::Size(1920, 1080), o), &header);
  ASSERT_EQ(rows.size(), 3u);
  // Detector ranks: move 0, pool box 1, small box 2; EdgeBoxes: small 0, pool box 1.
  // v / 2: move 1/1; pool box 1/2 + 1/2; small 1/3 + 1/1.
  EXPECT_DOUBLE_EQ(rows[0][0], 300);
  EXPECT_NEAR(rows[0][4], (1.0 / 3 + 1.0) / 2, 1e-6);
  EXPECT_DOUBLE_EQ(rows[1][0], 33);  // the move, first of the tie at 1 (the detector's order)
  EXPECT_NEAR(rows[1][4], 0.5, 1e-6);
  EXPECT_DOUBLE_EQ(rows[2][0], 30);
  EXPECT_NEAR(rows[2][4], 0.5, 1e-6);
}

TEST(ProposalRankingOptions, CheckNamesTheBadField) {
  ProposalRankingOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.fusion_k = 0.f;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("fusion_k"), std::string::npos) << why;
  o = {};
  o.fusion_edgeboxes_weight = -1.f;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("fusion_edgeboxes_weight"), std::string::npos) << why;
  o = {};
  o.relocalised_weight = 2.f;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("relocalised_weight"), std::string::npos) << why;
  EXPECT_THROW(RankProposals({}, o), UsageError);
}

TEST(ProposalOrder, NamesRoundTripAndBadNamesAreNamed) {
  for (ProposalOrder o : {ProposalOrder::kDetectorScore, ProposalOrder::kEdgeBoxes, ProposalOrder::kFused}) {
    EXPECT_EQ(ParseProposalOrder(ProposalOrderName(o)), o);
  }
  try {
    ParseProposalOrder("score");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'score'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("edgeboxes"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fused"), std::string::npos) << e.what();
  }
}

// A relocalised box is listed at the weight times its score in the
// detector order (the column holds the product) and not at all in the
// EdgeBoxes order.
TEST(ProposalsCsv, RelocalisedBoxesComeAtTheirWeightAndOnlyInTheDetectorOrder) {
  FrameResult result;
  ScoredBox move = Proposal(11, 20, 29, 40, 0.3f, 0.95f);
  move.relocalised = true;
  result.boxes = {move, Proposal(10, 20, 30, 40, 0.2f, 0.9f), Proposal(100, 100, 20, 20, 0.5f, 0.4f)};
  std::string header;
  const auto rows = ParseRows(ProposalsCsv(result, cv::Size(1920, 1080), {ProposalOrder::kDetectorScore, 0.3f}), &header);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows[0][0], 30);   // the pool's best box first
  EXPECT_DOUBLE_EQ(rows[1][0], 300);  // then 0.4 > 0.3 x 0.95
  EXPECT_DOUBLE_EQ(rows[2][0], 33);   // the move
  EXPECT_NEAR(rows[2][4], 0.3 * 0.95, 1e-6);
  const auto edge_rows = ParseRows(ProposalsCsv(result, cv::Size(1920, 1080), {ProposalOrder::kEdgeBoxes}), &header);
  ASSERT_EQ(edge_rows.size(), 2u);
  for (const auto& row : edge_rows) EXPECT_NE(row[0], 33);
}

TEST(DetectRunOptions, ProposalNmsAtMostOne) {
  DetectRunOptions o;
  o.model_path = "m.orgmodel";
  o.output_dir = "out";
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.proposal_nms = 0.75f;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.proposal_nms = 1.5f;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--proposal-nms"), std::string::npos) << why;
}

TEST(ProposalsCsv, HeaderOnlyWithoutProposals) {
  EXPECT_EQ(ProposalsCsv(FrameResult(), cv::Size(640, 480)), "x,y,w,h,objectness\n");
}

}  // namespace
}  // namespace org::detect
