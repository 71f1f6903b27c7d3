#include "eval/miss_diagnosis.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::eval {
namespace {

using detect::FrameResult;
using detect::ScoredBox;

ScoredBox Box(int x, int y, int w, int h, float score) {
  ScoredBox b;
  b.box = cv::Rect2f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(w), static_cast<float>(h));
  b.work_box = cv::Rect(x, y, w, h);
  b.score = score;
  return b;
}

// A 200 x 100 frame: floor everywhere but a wall strip (label 0) at the top,
// five obstacles, one for each cause, and three false blobs.
struct Scene {
  cv::Mat label = cv::Mat(100, 200, CV_8U, cv::Scalar(1));
  FrameResult result;
  Scene() {
    label.rowRange(0, 10).setTo(0);
    result.probability = cv::Mat(100, 200, CV_32F, cv::Scalar(0));
    const cv::Rect found(10, 40, 10, 10), no_proposal(40, 40, 10, 10), low(70, 40, 10, 10), not_in_map(100, 40, 10, 10),
        below(130, 40, 10, 10);
    for (const cv::Rect& r : {found, no_proposal, low, not_in_map, below}) label(r).setTo(2);
    result.probability(found).setTo(0.9f);
    result.probability(below).setTo(0.2f);
    result.probability(cv::Rect(130, 40, 10, 4)).setTo(0.9f);  // 40% of it above 0.5: missed
    // Proposals: a perfect box on each but `no_proposal` (there: IoU 0.25 only).
    result.boxes = {Box(10, 40, 10, 10, 0.9f), Box(40, 40, 20, 20, 0.8f), Box(70, 40, 10, 10, 0.1f),
                    Box(100, 40, 10, 10, 0.6f), Box(130, 40, 10, 10, 0.7f)};
    result.map_boxes = {result.boxes[0], result.boxes[1], result.boxes[4]};
    // False blobs: beside `found` (halo), under the wall, mid-floor.
    result.probability(cv::Rect(21, 40, 3, 10)).setTo(0.8f);
    result.probability(cv::Rect(60, 8, 10, 6)).setTo(0.8f);     // 2 rows on label 0 are dropped
    result.probability(cv::Rect(160, 70, 12, 12)).setTo(0.8f);
  }
};

TEST(MissDiagnosis, EachMissGetsItsCause) {
  Scene scene;
  MissDiagnosis diagnosis;
  diagnosis.AddFrame(scene.result, scene.label);
  const DiagnosisSummary s = diagnosis.Finish(0.5);
  ASSERT_EQ(s.instances.size(), 5u);
  EXPECT_EQ(s.causes, (std::vector<MissCause>{MissCause::kFound, MissCause::kNoProposal, MissCause::kLowScore,
                                               MissCause::kNotInMap, MissCause::kBelowThreshold}));
  EXPECT_NEAR(s.instances[1].best_proposal_iou, 0.25, 1e-9);
  EXPECT_FLOAT_EQ(s.instances[1].best_score, -1.0f);
  EXPECT_FLOAT_EQ(s.instances[2].best_score, 0.1f);
  EXPECT_TRUE(s.instances[4].in_map);
  EXPECT_FALSE(s.instances[3].in_map);
  EXPECT_FLOAT_EQ(s.instances[4].map_median, 0.2f);
  EXPECT_EQ(s.instances[0].area_px, 100);
  EXPECT_FLOAT_EQ(s.instances[0].fill, 1.0f);
  // At a lower threshold the low-map instance is found.
  EXPECT_EQ(diagnosis.Finish(0.1).causes[4], MissCause::kFound);
}

// With the sequence's label types each instance carries the type of its
// label value, in the JSON and in a by-type table; without them, none.
TEST(MissDiagnosis, InstancesCarryTheirObstacleType) {
  Scene scene;
  scene.label(cv::Rect(70, 40, 10, 10)).setTo(3);  // `low` is another obstacle
  const LabelTypes types = {{2, "box"}, {3, "cable"}};
  MissDiagnosis diagnosis;
  diagnosis.AddFrame(scene.result, scene.label, "f", &types);
  const DiagnosisSummary s = diagnosis.Finish(0.5);
  ASSERT_EQ(s.instances.size(), 5u);
  EXPECT_EQ(s.instances[0].type, "box");
  EXPECT_EQ(s.instances[2].type, "cable");
  EXPECT_EQ(s.causes[2], MissCause::kLowScore);
  const nlohmann::json j = s.ToJson();
  EXPECT_EQ(j["instances"][2]["type"], "cable");
  EXPECT_EQ(j["instances"][1]["type"], "box");
  const std::string table = s.Table();
  EXPECT_NE(table.find("instances by type"), std::string::npos) << table;
  EXPECT_NE(table.find("  cable"), std::string::npos) << table;
  MissDiagnosis untyped;
  untyped.AddFrame(scene.result, scene.label);
  const DiagnosisSummary u = untyped.Finish(0.5);
  EXPECT_TRUE(u.instances[0].type.empty());
  EXPECT_FALSE(u.ToJson()["instances"][0].contains("type"));
  EXPECT_EQ(u.Table().find("instances by type"), std::string::npos);
}

TEST(MissDiagnosis, FalseBlobsByPlace) {
  Scene scene;
  MissDiagnosis diagnosis;
  diagnosis.AddFrame(scene.result, scene.label, "scene_001_0000007");
  const DiagnosisSummary s = diagnosis.Finish(0.5);
  // In raster order of their first pixel: wall, halo (1 px gap to `found`), floor.
  ASSERT_EQ(s.false_blobs.size(), 3u);
  EXPECT_EQ(s.false_blobs[0].place, BlobPlace::kWall);
  EXPECT_EQ(s.false_blobs[0].area_px, 40);  // 10 x 4 rows on labelled pixels
  EXPECT_EQ(s.false_blobs[1].place, BlobPlace::kHalo);
  EXPECT_EQ(s.false_blobs[1].area_px, 30);
  EXPECT_EQ(s.false_blobs[2].place, BlobPlace::kFloor);
  EXPECT_EQ(s.false_blobs[2].area_px, 144);
  EXPECT_NE(s.Table().find("near obstacle"), std::string::npos);
  EXPECT_EQ(s.ToJson()["false_blobs"].size(), 3u);
  EXPECT_EQ(s.ToJson()["false_blobs"][2]["frame_name"], "scene_001_0000007");  // where to look
  EXPECT_EQ(s.ToJson()["instances"][0]["frame_name"], "scene_001_0000007");
  // Touching `found`, the halo joins it: 100 of 140 px on GT, a true blob.
  scene.result.probability(cv::Rect(20, 40, 4, 10)).setTo(0.8f);
  MissDiagnosis second;
  second.AddFrame(scene.result, scene.label);
  const DiagnosisSummary t = second.Finish(0.5);
  ASSERT_EQ(t.false_blobs.size(), 2u);
  EXPECT_EQ(t.false_blobs[0].place, BlobPlace::kWall);
  EXPECT_EQ(t.false_blobs[1].place, BlobPlace::kFloor);
}

TEST(MissDiagnosis, ThinShapesThatNoBoxFitsAreToldApart) {
  // A 1 px diagonal cable of 41 px (a box on n of its pixels holds n^2, so
  // the best IoU is max_n n / (n^2 + 41 - n) = 6 / 71) and a square, neither
  // with a proposal.
  cv::Mat label(100, 200, CV_8U, cv::Scalar(1));
  cv::line(label, cv::Point(20, 20), cv::Point(60, 60), cv::Scalar(2), 1);
  label(cv::Rect(120, 30, 12, 12)).setTo(2);
  FrameResult result;
  result.probability = cv::Mat(100, 200, CV_32F, cv::Scalar(0));
  result.boxes = {Box(150, 60, 10, 10, 0.9f)};
  MissDiagnosis diagnosis;
  diagnosis.AddFrame(result, label);
  const DiagnosisSummary s = diagnosis.Finish(0.5);
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_NEAR(s.instances[0].best_possible_iou, 6.0 / 71.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.instances[1].best_possible_iou, 1.0);
  EXPECT_EQ(s.causes, (std::vector<MissCause>{MissCause::kNoBoxFits, MissCause::kNoProposal}));
  EXPECT_NE(s.Table().find("no box fits"), std::string::npos);
  EXPECT_EQ(s.ToJson()["instances"][0]["cause"], "no box fits");
  // An L of two bars: the best box is one bar (IoU 10 / 19), not the whole (19 / 100).
  cv::Mat l_shape(20, 20, CV_8U, cv::Scalar(0));
  l_shape(cv::Rect(0, 0, 1, 10)).setTo(1);
  l_shape(cv::Rect(0, 9, 10, 1)).setTo(1);
  EXPECT_NEAR(BestPossibleBoxIoU(l_shape, cv::Rect(0, 0, 10, 10)), 10.0 / 19.0, 1e-9);
}

// The box-IoU target's view of a thin shape: a proposal on the cable's
// bounding box has pixel IoU 41 / 1681 with it (no good box by pixels) but
// box IoU 1, and its score is what the forest gave the cable.
TEST(MissDiagnosis, BoxIoUOfTheBestProposalOnAThinShape) {
  cv::Mat label(100, 200, CV_8U, cv::Scalar(1));
  cv::line(label, cv::Point(20, 20), cv::Point(60, 60), cv::Scalar(2), 1);
  FrameResult result;
  result.probability = cv::Mat(100, 200, CV_32F, cv::Scalar(0));
  result.boxes = {Box(20, 20, 41, 41, 0.35f), Box(22, 22, 41, 41, 0.6f), Box(150, 60, 10, 10, 0.9f)};
  MissDiagnosis diagnosis;
  diagnosis.AddFrame(result, label);
  const DiagnosisSummary s = diagnosis.Finish(0.5);
  ASSERT_EQ(s.instances.size(), 1u);
  EXPECT_EQ(s.causes[0], MissCause::kNoBoxFits);
  EXPECT_FLOAT_EQ(s.instances[0].best_score, -1.0f);
  EXPECT_DOUBLE_EQ(s.instances[0].best_box_iou, 1.0);
  // Both cable boxes have box IoU >= 0.5 (the second 39^2 / (2 41^2 - 39^2)); the better score counts.
  EXPECT_FLOAT_EQ(s.instances[0].best_box_score, 0.6f);
  EXPECT_FLOAT_EQ(s.ToJson()["instances"][0]["best_box_score"].get<float>(), 0.6f);
}

TEST(MissDiagnosis, RejectsBadOptionsAndSizes) {
  DiagnosisOptions bad;
  bad.good_iou = 0;
  EXPECT_THROW(MissDiagnosis{bad}, Error);
  Scene scene;
  MissDiagnosis diagnosis;
  EXPECT_THROW(diagnosis.AddFrame(scene.result, cv::Mat(10, 10, CV_8U, cv::Scalar(1))), Error);
}

}  // namespace
}  // namespace org::eval
