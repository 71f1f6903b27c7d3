// End to end: a tiny generated dataset (train and test sequences rendered
// by sim/), a tiny model trained on the train split, then `org eval` on the
// test split: report.json with 201 thresholds per variant and numbers in
// range, the ROC PNG and CSVs; and RunEvalImpl with the robustness options
// and the authors' MIFP rule.

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "detect/trainer.h"
#include "eval/eval_runner.h"
#include "sim/sim_sequence.h"
#include "tests/support/test_dir.h"

namespace org::eval {
namespace {

using detect::ObstacleModel;
using detect::TrainObstacleModel;
using detect::TrainOptions;

void RenderSplit(const std::filesystem::path& root, const std::string& split, uint64_t seed,
                 std::vector<sim::ObstacleType> obstacles, sim::FloorFamily floor) {
  sim::SimSequenceSpec spec;
  spec.width = 320;
  spec.height = 180;
  spec.frames = 10;
  spec.step = 0.06;
  spec.seed = seed;
  spec.floor = floor;
  spec.reflection_strength = 0.6;
  spec.obstacles = std::move(obstacles);
  spec.obstacle_distance = 1.6;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  sim::WriteSimSequence(seq, root, {split, seq.scene_name, "001"}, /*write_calibration=*/true, /*label_every=*/2);
}

class EvalE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new org::testing::TestDir();
    RenderSplit(dir_->path() / "data", "train", 11, {sim::ObstacleType::kBox, sim::ObstacleType::kBottle},
                sim::FloorFamily::kTiles);
    RenderSplit(dir_->path() / "data", "test", 12, {sim::ObstacleType::kStool}, sim::FloorFamily::kMarble);
    TrainOptions train;
    train.variants = true;
    train.forest.num_trees = 8;
    const ObstacleModel model = TrainObstacleModel({dir_->path() / "data"}, train);
    model.Save(dir_->path() / "model.orgmodel");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static org::testing::TestDir* dir_;
};
org::testing::TestDir* EvalE2E::dir_ = nullptr;

void ExpectSaneVariant(const nlohmann::json& v) {
  ASSERT_EQ(v["curve"].size(), 201u) << v["name"];
  for (const auto& p : v["curve"]) {
    for (const char* key : {"tpr", "fpr", "itpr"}) {
      EXPECT_GE(p[key].get<double>(), 0.0);
      EXPECT_LE(p[key].get<double>(), 1.0);
    }
    EXPECT_GE(p["mifp"].get<double>(), 0.0);
  }
  // TPR and FPR never grow with the threshold.
  EXPECT_GE(v["curve"][0]["tpr"].get<double>(), v["curve"][200]["tpr"].get<double>());
  EXPECT_DOUBLE_EQ(v["curve"][200]["fpr"].get<double>(), 0.0);
  EXPECT_GT(v["gt_instances"].get<int>(), 0);
}

TEST_F(EvalE2E, OrgEvalWritesTheReport) {
  const std::string binary = org::testing::OrgBinary();
  if (binary.empty()) GTEST_SKIP() << "ORG_BINARY not set";
  const auto out = dir_->path() / "eval";
  // A small authors-format reference curve to overlay.
  std::ofstream(dir_->path() / "ref.csv") << "thresh,TPR,FPR,ITPR_IDR,MIFP_IFP\n0.000,0.9,0.08,0.9,3.0\n"
                                             "0.500,0.7,0.02,0.75,1.9\n1.000,0.0,0.0,0.0,0.0\n";
  std::string output;
  const int rc = org::testing::RunCommand(binary + " eval " + (dir_->path() / "data").string() + " --model " +
                                              (dir_->path() / "model.orgmodel").string() + " -o " + out.string() +
                                              " --variants --reference-roc " + (dir_->path() / "ref.csv").string(),
                                          &output);
  ASSERT_EQ(rc, 0) << output;
  EXPECT_THAT(output, ::testing::HasSubstr("AGR+AR (feature H)"));
  EXPECT_THAT(output, ::testing::HasSubstr("ITPR"));
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(out / "report.json"));
  EXPECT_EQ(report["format"], "org-eval-report/1");
  EXPECT_EQ(report["frames"].get<int>(), 5);  // frames 1, 3, 5, 7, 9 are labelled
  ASSERT_EQ(report["variants"].size(), 6u);
  for (const auto& v : report["variants"]) {
    ExpectSaneVariant(v);
    EXPECT_TRUE(std::filesystem::exists(out / ("roc_" + v["slug"].get<std::string>() + ".csv")));
  }
  EXPECT_TRUE(report["variants"][5].contains("homography"));
  EXPECT_TRUE(report.contains("reference"));
  // The breakdown at each operating point: frame 1 has no partner; no sim_test.json, so no types.
  for (const auto& v : report["variants"]) {
    EXPECT_FALSE(v.contains("by_type")) << v["name"];
    EXPECT_EQ(v["paired"]["frames"], report["frames_with_pair"]) << v["name"];
    EXPECT_EQ(v["unpaired"]["frames"].get<int>(), 5 - report["frames_with_pair"].get<int>()) << v["name"];
    EXPECT_GE(v["unpaired"]["frames"].get<int>(), 1) << v["name"];
    int instances = 0, found = 0;
    for (const auto& g : v["by_size"]) {
      instances += g["instances"].get<int>();
      found += g["found"].get<int>();
    }
    EXPECT_EQ(instances, v["gt_instances"].get<int>()) << v["name"];
    EXPECT_NEAR(static_cast<double>(found) / instances, v["operating_point"]["itpr"].get<double>(), 1e-12);
  }
  EXPECT_THAT(output, ::testing::HasSubstr("AGR+AR at its operating point"));
  EXPECT_THAT(output, ::testing::HasSubstr("without a partner"));
  const cv::Mat png = cv::imread((out / "roc.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_GT(png.cols, 500);
  const RocCurve csv = ReadRocCsv(out / "roc_agr-ar.csv");
  EXPECT_EQ(csv.points.size(), 201u);
}

TEST_F(EvalE2E, RobustnessOptionsAndAuthorsRule) {
  EvalOptions options;
  options.model_path = dir_->path() / "model.orgmodel";
  options.output_dir = dir_->path() / "eval-noise";
  options.perturbation.odom_noise_translation = 0.05;
  options.perturbation.odom_noise_rotation = 0.011;
  options.perturbation.motion_blur_kernel = 5;
  options.metrics.mifp_rule = MifpRule::kAuthorsCode;
  options.max_frames = 3;
  options.quiet = true;
  options.diagnose = true;
  const EvalReport report = RunEvalImpl({dir_->path() / "data"}, options);
  EXPECT_EQ(report.frames, 3u);
  // --diagnose: every GT instance of the 3 frames gets a cause, at the operating threshold.
  ASSERT_TRUE(report.diagnosis.has_value());
  EXPECT_EQ(report.diagnosis_variant, "AGR+AR");
  EXPECT_EQ((*report.diagnosis)["instances"].size(),
            static_cast<size_t>(report.variants[0].curve.gt_instances));
  EXPECT_DOUBLE_EQ((*report.diagnosis)["threshold"].get<double>(), report.variants[0].operating.threshold);
  EXPECT_TRUE(std::filesystem::exists(options.output_dir / "diagnosis.json"));
  EXPECT_THAT(report.diagnosis_table, ::testing::HasSubstr("false blobs"));
  ASSERT_EQ(report.variants.size(), 1u);
  EXPECT_EQ(report.variants[0].name, "AGR+AR");
  EXPECT_EQ(report.variants[0].curve.points.size(), 201u);
  EXPECT_EQ(report.mifp_rule, "authors");
  EXPECT_THAT(report.perturbation, ::testing::HasSubstr("motion-blur k=5"));
  EXPECT_TRUE(std::filesystem::exists(options.output_dir / "report.json"));
  EXPECT_TRUE(report.detector["plane_sweep"].get<bool>());  // the map's default
  EXPECT_FALSE(report.detector["geometry_proposals"].get<bool>());
  // The model trained with today's defaults refines the yaw; under up to
  // 0.011 rad of noise per pair the corrections are of that size.
  EXPECT_TRUE(report.yaw_refinement.enabled);
  EXPECT_EQ(report.yaw_refinement.pairs, report.frames_with_pair);
  ASSERT_GT(report.yaw_refinement.applied, 0u);
  EXPECT_LE(report.yaw_refinement.abs_max_rad, 0.02);
  EXPECT_GT(report.yaw_refinement.abs_max_rad, 1e-4);
  EvalOptions bad = options;
  bad.model_path.clear();
  EXPECT_THROW(RunEvalImpl({dir_->path() / "data"}, bad), UsageError);
}

// With ROOT/sim_test.json the instances get the types of their label values.
TEST_F(EvalE2E, ObstacleTypesFromTheSimManifest) {
  const std::filesystem::path manifest = dir_->path() / "data" / "sim_test.json";
  const std::string scene = Dataset::Open(dir_->path() / "data").Sequences("test").front().scene;
  std::ofstream(manifest) << R"({"scenes": [{"name": ")" << scene
                          << R"(", "sequences": [{"seq": "001", "obstacles": [{"label": 2, "type": "stool"}]}]}]})";
  EvalOptions options;
  options.model_path = dir_->path() / "model.orgmodel";
  options.output_dir = dir_->path() / "eval-types";
  options.variant = "AR";
  options.quiet = true;
  const EvalReport report = RunEvalImpl({dir_->path() / "data"}, options);
  std::filesystem::remove(manifest);
  ASSERT_EQ(report.variants.size(), 1u);
  ASSERT_TRUE(report.variants[0].breakdown.has_value());
  const BreakdownSummary& b = *report.variants[0].breakdown;
  ASSERT_TRUE(b.has_types);
  long long typed = 0;
  for (const InstanceGroup& g : b.by_type) typed += g.instances;
  EXPECT_EQ(typed, report.variants[0].curve.gt_instances);
  EXPECT_EQ(b.by_type.front().name, "stool");
  EXPECT_THAT(report.BreakdownTable(), ::testing::HasSubstr("ITPR by obstacle type"));
  const nlohmann::json json = nlohmann::json::parse(std::ifstream(options.output_dir / "report.json"));
  EXPECT_EQ(json["variants"][0]["by_type"][0]["type"], "stool");
}

// The real pipeline's confidences on rendered data reach both forests of
// AGR+AR once the cut lies inside their range; with the defaults (lost
// points at fb 100 px, tau_gc 0.1) none can fall below the cut, since
// Lambda = 1/sqrt(mean fb) >= 1/sqrt(100).
TEST_F(EvalE2E, ConfidenceRoutingReachesBothForests) {
  EvalOptions options;
  options.model_path = dir_->path() / "model.orgmodel";
  options.output_dir = dir_->path() / "eval-routing";
  options.quiet = true;
  const EvalReport base = RunEvalImpl({dir_->path() / "data"}, options);
  ASSERT_EQ(base.variants.size(), 1u);
  const RoutingStats& r0 = base.variants[0].routing;
  EXPECT_GT(r0.boxes, 0u);
  EXPECT_GT(r0.by_agr, 0u);
  EXPECT_EQ(r0.by_agr + r0.ar_low_confidence + r0.ar_no_geometry, r0.boxes);
  EXPECT_GT(base.confidence.boxes_with_geometry, 0u);
  EXPECT_GT(base.confidence.tracked, 0u);

  options.confidence_threshold = base.confidence.confidence_median;
  options.output_dir = dir_->path() / "eval-routing-median";
  const EvalReport median = RunEvalImpl({dir_->path() / "data"}, options);
  const RoutingStats& r1 = median.variants[0].routing;
  EXPECT_GT(r1.ar_low_confidence, r1.boxes / 10) << "about half the boxes with geometry go to AR";
  EXPECT_GT(r1.by_agr, r1.boxes / 10);
  EXPECT_EQ(r1.by_agr + r1.ar_low_confidence + r1.ar_no_geometry, r1.boxes);
}

// --common-pair-travel keeps only the frames with a partner that far back.
TEST_F(EvalE2E, CommonPairTravelSelectsPairedFrames) {
  EvalOptions options;
  options.model_path = dir_->path() / "model.orgmodel";
  options.output_dir = dir_->path() / "eval-common";
  options.common_pair_travel_m = 0.2;  // 0.06 m per frame: frames 4, 6, 8 of the labelled 0, 2, .., 8
  options.min_travel_m = 0.1;
  options.quiet = true;
  const EvalReport report = RunEvalImpl({dir_->path() / "data"}, options);
  EXPECT_EQ(report.frames, 3u);
  EXPECT_EQ(report.frames_with_pair, report.frames);
}

}  // namespace
}  // namespace org::eval
