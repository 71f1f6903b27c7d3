// End to end: `org train edges` on a tiny rendered root, then an obstacle
// model trained on those edges (`org train --edges structured-forest`),
// which `org detect` then runs with the same edges; and the loader's
// boundary truth.

#include "detect/edge_model_training.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "detect/detector.h"
#include "detect/obstacle_model.h"
#include "detect/structured_edge_forest.h"
#include "sim/sim_sequence.h"
#include "tests/support/test_dir.h"

namespace org::detect {
namespace {

using ::testing::HasSubstr;

void RenderRoot(const std::filesystem::path& root) {
  sim::SimSequenceSpec spec;
  spec.width = 256;
  spec.height = 144;
  spec.frames = 6;
  spec.step = 0.08;
  spec.seed = 21;
  spec.floor = sim::FloorFamily::kTiles;
  spec.reflection_strength = 0.5;
  spec.obstacles = {sim::ObstacleType::kBox, sim::ObstacleType::kBottle};
  spec.obstacle_distance = 1.4;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  sim::WriteSimSequence(seq, root, {"train", seq.scene_name, "001"}, /*write_calibration=*/true, /*label_every=*/1);
}

class EdgeTrainingE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new org::testing::TestDir();
    RenderRoot(dir_->path() / "data");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static org::testing::TestDir* dir_;
};
org::testing::TestDir* EdgeTrainingE2E::dir_ = nullptr;

TEST_F(EdgeTrainingE2E, LoaderResizesFramesAndKeepsTheFloorOneRegion) {
  EdgeTrainingDataOptions o;
  o.working_width = 128;
  o.progress.quiet = true;
  const EdgeTrainingData data = LoadEdgeTrainingData({dir_->path() / "data"}, o);
  ASSERT_EQ(data.frames.size(), 6u);
  for (const EdgeTrainingFrame& f : data.frames) {
    EXPECT_EQ(f.rgb.size(), cv::Size(128, 72));
    EXPECT_EQ(f.segments.size(), cv::Size(128, 72));
    double lo, hi;
    cv::minMaxLoc(f.segments, &lo, &hi);
    EXPECT_GE(lo, 0);
    EXPECT_GE(hi, 2) << "an obstacle is in view";
  }
  o.max_frames = 2;
  EXPECT_EQ(LoadEdgeTrainingData({dir_->path() / "data"}, o).frames.size(), 2u);
  o.split = "test";
  EXPECT_THAT(org::testing::ErrorOf([&] { LoadEdgeTrainingData({dir_->path() / "data"}, o); }), HasSubstr("no sequences"));
}

TEST_F(EdgeTrainingE2E, TrainEdgesThenAnObstacleModelOnThemThenDetect) {
  const std::string binary = org::testing::OrgBinary();
  if (binary.empty()) GTEST_SKIP() << "ORG_BINARY not set";
  const auto data = dir_->path() / "data";
  const auto models = dir_->path() / "models";
  std::filesystem::create_directories(models);
  std::string out;
  ASSERT_EQ(org::testing::RunCommand(binary + " train edges " + data.string() + " -o " + (models / "e.yml.gz").string() +
                                         " --trees 2 --positives 40 --negatives 40 --working-width 256",
                                     &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("boundary truth"));
  EXPECT_THAT(out, HasSubstr("wrote"));
  const StructuredEdgeForest forest = StructuredEdgeForest::Load(models / "e.yml.gz");
  EXPECT_EQ(forest.trees.size(), 2u);
  EXPECT_EQ(forest.info.frames, 6u);

  ASSERT_EQ(org::testing::RunCommand(binary + " train " + data.string() + " -o " + (models / "m.orgmodel").string() +
                                         " --edges structured-forest --edge-model " + (models / "e.yml.gz").string() +
                                         " --trees 4 --working-width 256 --min-travel 0.05",
                                     &out),
            0)
      << out;
  // The model names its edges relative to its own folder, so the pair can move together.
  const auto moved = dir_->path() / "moved";
  std::filesystem::create_directories(moved);
  std::filesystem::copy_file(models / "m.orgmodel", moved / "m.orgmodel");
  std::filesystem::copy_file(models / "e.yml.gz", moved / "e.yml.gz");
  const ObstacleModel model = ObstacleModel::Load(moved / "m.orgmodel");
  EXPECT_EQ(model.info.edge_method, "structured-forest");
  EXPECT_EQ(std::filesystem::path(model.info.edge_model), moved / "e.yml.gz");
  const DetectorOptions options = DetectorOptions::FromModel(model);
  EXPECT_EQ(options.edges.method, EdgeMethod::kStructuredForest);

  ASSERT_EQ(org::testing::RunCommand(binary + " detect " + data.string() + " --model " + (moved / "m.orgmodel").string() +
                                         " -o " + (dir_->path() / "det").string() + " --no-images --proposals",
                                     &out),
            0)
      << out;
  EXPECT_TRUE(std::filesystem::exists(dir_->path() / "det" / "detections.jsonl"));
  // --proposals: one CSV per frame, best first by the default (fused) order;
  // the EdgeBoxes order lists the same boxes but the relocalised ones.
  ASSERT_EQ(org::testing::RunCommand(binary + " detect " + data.string() + " --model " + (moved / "m.orgmodel").string() +
                                         " -o " + (dir_->path() / "det-eb").string() +
                                         " --no-images --proposals --proposals-order edgeboxes",
                                     &out),
            0)
      << out;
  size_t csv_files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir_->path() / "det")) {
    if (!entry.path().filename().string().ends_with("_proposals.csv")) continue;
    ++csv_files;
    const auto other = dir_->path() / "det-eb" / std::filesystem::relative(entry.path(), dir_->path() / "det");
    std::multiset<std::string> boxes[2];
    for (int k = 0; k < 2; ++k) {
      std::istringstream in(ReadTextFile(k == 0 ? entry.path() : other));
      std::string line;
      std::getline(in, line);
      EXPECT_EQ(line, "x,y,w,h,objectness") << entry.path();
      double previous = 1e9;
      while (std::getline(in, line)) {
        const size_t comma = line.rfind(',');
        ASSERT_NE(comma, std::string::npos) << line;
        const double objectness = std::stod(line.substr(comma + 1));
        EXPECT_LE(objectness, previous) << entry.path() << ": not best first at " << line;
        previous = objectness;
        boxes[k].insert(line.substr(0, comma));
      }
    }
    EXPECT_FALSE(boxes[1].empty()) << entry.path();
    // The fused order lists the pool and the relocalised boxes (side moves
    // of the best), the EdgeBoxes order the pool alone.
    EXPECT_TRUE(std::includes(boxes[0].begin(), boxes[0].end(), boxes[1].begin(), boxes[1].end())) << entry.path();
    EXPECT_GT(boxes[0].size(), boxes[1].size()) << entry.path();
  }
  EXPECT_EQ(csv_files, 6u);
  // --relocalise 0 --trims 0 lists the pool alone (as many rows as the
  // EdgeBoxes order); --relocalise 0 alone keeps the edge trims, rows beyond
  // the pool.
  auto rows_of = [](const std::filesystem::path& csv) {
    const std::string text = ReadTextFile(csv);
    return std::count(text.begin(), text.end(), '\n');
  };
  for (const auto& [flags, name] : {std::pair{" --relocalise 0 --trims 0", "det-pool"},
                                    std::pair{" --relocalise 0", "det-trims"}}) {
    const auto out_dir = dir_->path() / name;
    ASSERT_EQ(org::testing::RunCommand(binary + " detect " + data.string() + " --model " +
                                           (moved / "m.orgmodel").string() + " -o " + out_dir.string() +
                                           " --no-images --proposals" + flags,
                                       &out),
              0)
        << out;
    size_t equal = 0, more = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir_->path() / "det-eb")) {
      if (!entry.path().filename().string().ends_with("_proposals.csv")) continue;
      const auto pool = rows_of(entry.path());
      const auto rows = rows_of(out_dir / std::filesystem::relative(entry.path(), dir_->path() / "det-eb"));
      equal += rows == pool;
      more += rows > pool;
    }
    if (std::string(name) == "det-pool") {
      EXPECT_EQ(equal, 6u) << flags;
    } else {
      EXPECT_GT(more, 0u) << flags;
    }
  }
  // org eval proposals scores those CSVs against the labels.
  ASSERT_EQ(org::testing::RunCommand(binary + " eval proposals " + data.string() + " --split '' --proposals " +
                                         (dir_->path() / "det").string() + " --json " +
                                         (dir_->path() / "recall.json").string(),
                                     &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("proposal recall (%)"));
  const nlohmann::json recall = nlohmann::json::parse(ReadTextFile(dir_->path() / "recall.json"));
  EXPECT_GT(recall["frames"].get<int>(), 0) << out;
  EXPECT_EQ(recall["missing_csv"].get<int>(), 0) << out;
  EXPECT_GT(recall["groups"]["all"]["instances"].get<int>(), 0) << out;
  // Every frame's line says how far the tracks turned its odometry step (null without a pair).
  EXPECT_THAT(ReadTextFile(dir_->path() / "det" / "detections.jsonl"), HasSubstr("\"yaw_correction_rad\":"));
  // Without its edge model the obstacle model cannot run: the error names the file.
  std::filesystem::remove(moved / "e.yml.gz");
  EXPECT_NE(org::testing::RunCommand(binary + " detect " + data.string() + " --model " + (moved / "m.orgmodel").string() +
                                         " -o " + (dir_->path() / "det2").string() + " --no-images",
                                     &out),
            0);
  EXPECT_THAT(out, HasSubstr("e.yml.gz"));
}

TEST_F(EdgeTrainingE2E, BadCommandLinesAreUsageErrors) {
  const std::string binary = org::testing::OrgBinary();
  if (binary.empty()) GTEST_SKIP() << "ORG_BINARY not set";
  std::string out;
  const std::string data = (dir_->path() / "data").string();
  EXPECT_EQ(org::testing::RunCommand(binary + " train edges " + data + " -o " + (dir_->path() / "x.png").string(), &out), 2)
      << out;
  EXPECT_THAT(out, HasSubstr(".yml"));
  EXPECT_EQ(org::testing::RunCommand(binary + " train " + data + " -o m.orgmodel --edges structured-forest", &out), 2) << out;
  EXPECT_THAT(out, HasSubstr("--edge-model"));
  EXPECT_EQ(org::testing::RunCommand(binary + " train " + data, &out), 2) << out;
  EXPECT_THAT(out, HasSubstr("--output"));
}

}  // namespace
}  // namespace org::detect
