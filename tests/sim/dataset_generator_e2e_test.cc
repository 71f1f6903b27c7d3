// `org sim dataset` as a library call: layout, determinism, options.

#include "sim/dataset_generator.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "capture/dataset/object_ids.h"
#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::sim {
namespace {

namespace fs = std::filesystem;

SimDatasetOptions Tiny(const fs::path& out, uint64_t seed) {
  SimDatasetOptions o;
  o.out = out;
  o.split = "test";
  o.scenes = 2;
  o.sequences = 1;
  o.frames = 3;
  o.seed = seed;
  o.rig.width = 160;
  o.rig.height = 90;
  o.progress.quiet = true;
  return o;
}

std::map<std::string, std::string> ReadTree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    files[fs::relative(e.path(), root).string()] = ss.str();
  }
  return files;
}

TEST(SimDataset, WritesAReadableOrgLayout) {
  testing::TestDir dir;
  SimDatasetOptions o = Tiny(dir.path(), 1);
  o.label_every = 2;
  const SimDatasetSummary s = GenerateDataset(o);
  EXPECT_EQ(s.frames, 6);
  EXPECT_EQ(s.labels, 4);  // frames 1 and 3 of each sequence
  EXPECT_GT(s.bytes, 0u);
  const Dataset dataset = Dataset::Open(dir.path());
  const auto ids = dataset.Sequences("test");
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_THAT(ids[0].scene, ::testing::MatchesRegex("01_(Hall|Corridor|Office)_(Tiles|Marble|Wood|Plain)"));
  const Sequence seq = Sequence::Open(dir.path(), ids[0]);
  ASSERT_EQ(seq.size(), 3u);
  EXPECT_TRUE(seq.frames()[0].label_path.has_value());
  EXPECT_FALSE(seq.frames()[1].label_path.has_value());
  const cv::Mat label = *seq.ReadLabel(0);
  EXPECT_GT(cv::countNonZero(label == 1), 1000);  // floor
  const CalibrationBundle calib = CalibrationBundle::Read(dir / "calibration.yaml");
  EXPECT_EQ(calib.camera.width, 160);
  EXPECT_TRUE(fs::exists(dir / "sim_test.json"));
}

TEST(SimDataset, SameSeedSameBytesOtherSeedOtherScenes) {
  testing::TestDir a, b, c;
  GenerateDataset(Tiny(a.path(), 7));
  GenerateDataset(Tiny(b.path(), 7));
  GenerateDataset(Tiny(c.path(), 8));
  const auto fa = ReadTree(a.path()), fb = ReadTree(b.path()), fc = ReadTree(c.path());
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    if (name == "calibration.yaml") continue;  // provenance carries the date
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between two runs with the same seed";
  }
  EXPECT_NE(fa.at("sim_test.json"), fc.at("sim_test.json"));
  int differing = 0;
  for (const auto& [name, bytes] : fc) differing += !fa.count(name) || fa.at(name) != bytes;
  EXPECT_GT(differing, 6);
}

TEST(SimDataset, SecondSplitReusesTheRootsRig) {
  testing::TestDir dir;
  SimDatasetOptions train = Tiny(dir.path(), 3);
  train.split = "train";
  train.scenes = 1;
  GenerateDataset(train);
  const CalibrationBundle first = CalibrationBundle::Read(dir / "calibration.yaml");
  SimDatasetOptions test = Tiny(dir.path(), 99);
  test.scenes = 1;
  test.first_scene_number = 51;
  test.scene.floor_families = {FloorFamily::kMarble};
  test.obstacles.types = {ObstacleType::kCable};
  GenerateDataset(test);
  const CalibrationBundle second = CalibrationBundle::Read(dir / "calibration.yaml");
  EXPECT_EQ(first.camera.fx, second.camera.fx);
  const auto ids = Dataset::Open(dir.path()).Sequences("test");
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_THAT(ids[0].scene, ::testing::MatchesRegex("51_.*_Marble"));
  SimDatasetOptions other_size = test;
  other_size.rig.width = 320;
  EXPECT_THROW(GenerateDataset(other_size), UsageError);
}

// The rig is drawn inside the mount ranges given (`org sim dataset
// --camera-height-min ...`): an ORG-like low, level camera.
TEST(SimDataset, RigDrawnInsideTheGivenMountRanges) {
  testing::TestDir dir;
  SimDatasetOptions o = Tiny(dir.path(), 5);
  o.scenes = 1;
  o.rig.min_height = 0.15;
  o.rig.max_height = 0.17;
  o.rig.min_pitch_deg = 1;
  o.rig.max_pitch_deg = 3;
  o.rig.min_fov_deg = o.rig.max_fov_deg = 68;
  GenerateDataset(o);
  const CalibrationBundle rig = CalibrationBundle::Read(dir / "calibration.yaml");
  EXPECT_GE(rig.ground.distance, 0.15);
  EXPECT_LE(rig.ground.distance, 0.17);
  // The floor's normal in the camera frame is (0, -cos p, -sin p) up to the roll.
  const double pitch_deg = std::asin(-rig.ground.normal.z()) * 180 / M_PI;
  EXPECT_GE(pitch_deg, 0.9);
  EXPECT_LE(pitch_deg, 3.1);
  EXPECT_NEAR(2 * std::atan(0.5 * rig.camera.width / rig.camera.fx) * 180 / M_PI, 68, 0.5);
}

TEST(SimDataset, ObjectIdsBesideEveryLabel) {
  testing::TestDir dir;
  SimDatasetOptions o = Tiny(dir.path(), 2);
  o.scenes = 1;
  o.label_every = 2;
  GenerateDataset(o);
  const auto ids = Dataset::Open(dir.path()).Sequences("test");
  ASSERT_EQ(ids.size(), 1u);
  const Sequence seq = Sequence::Open(dir.path(), ids[0]);
  const cv::Size size(160, 90);
  for (size_t i = 0; i < seq.size(); ++i) {
    const std::optional<cv::Mat> objects = ReadObjectIds(seq.paths(), seq.frames()[i].number, size);
    ASSERT_EQ(objects.has_value(), seq.frames()[i].label_path.has_value()) << "frame " << i;
    if (!objects) continue;
    const cv::Mat label = *seq.ReadLabel(i);
    EXPECT_EQ(cv::countNonZero((label == 1) != (*objects == 1)), 0);  // the floor is 1, and only it
    EXPECT_EQ(cv::countNonZero(*objects == 0), cv::countNonZero((*objects == 0) & (label == 0)));
    double max_id = 0;
    cv::minMaxLoc(*objects, nullptr, &max_id);
    EXPECT_GT(max_id, 2);  // walls, furniture, obstacles
  }
  testing::TestDir none;
  o.out = none.path();
  o.write_object_ids = false;
  GenerateDataset(o);
  EXPECT_FALSE(fs::exists(none / "objects"));
}

TEST(SimDataset, RandomizedLookChangesImagesOnly) {
  // Same seed with and without the look: same rooms, paths and obstacles
  // (labels, object ids, odometry), other pixels; and the look is recorded.
  testing::TestDir plain, look, again;
  SimDatasetOptions o = Tiny(plain.path(), 4);
  GenerateDataset(o);
  o.RandomizeLook();
  o.look.jpeg_probability = 1.0;
  o.out = look.path();
  GenerateDataset(o);
  o.out = again.path();
  GenerateDataset(o);
  const auto fp = ReadTree(plain.path()), fl = ReadTree(look.path()), fa = ReadTree(again.path());
  ASSERT_EQ(fp.size(), fl.size());
  int images = 0;
  for (const auto& [name, bytes] : fl) {
    if (name == "calibration.yaml") continue;
    ASSERT_TRUE(fa.count(name)) << name;
    EXPECT_TRUE(bytes == fa.at(name)) << name << " differs between two runs with the same seed";
    ASSERT_TRUE(fp.count(name)) << name;
    if (name.rfind("image/", 0) == 0) {
      images += 1;
      EXPECT_FALSE(bytes == fp.at(name)) << name << " has the plain look";
    } else if (name.find("sim_test.json") == std::string::npos) {
      EXPECT_TRUE(bytes == fp.at(name)) << name << " changed with the look";
    }
  }
  EXPECT_EQ(images, 6);
  const nlohmann::json manifest = nlohmann::json::parse(fl.at("sim_test.json"));
  EXPECT_TRUE(manifest.contains("look"));
  const nlohmann::json& scene = manifest["scenes"][0];
  EXPECT_TRUE(scene.contains("floor_look"));
  const nlohmann::json& seq_look = scene["sequences"][0]["look"];
  for (const char* key : {"exposure", "white_balance", "vignetting", "defocus_radius_px", "read_noise", "shot_noise"})
    EXPECT_TRUE(seq_look.contains(key)) << key;
  ASSERT_EQ(seq_look["jpeg_quality"].size(), 3u);
  EXPECT_GE(seq_look["jpeg_quality"][0].get<int>(), 55);
  EXPECT_FALSE(nlohmann::json::parse(fp.at("sim_test.json")).contains("look"));
}

TEST(SimDatasetOptions, CheckNamesTheBadOption) {
  SimDatasetOptions o;
  std::string why;
  EXPECT_FALSE(o.Check(&why));  // no --out
  EXPECT_THAT(why, ::testing::HasSubstr("--out"));
  o.out = "x";
  o.split = "val";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("split"));
  o.split = "train";
  o.scene.reflection_min = 0.8;
  o.scene.reflection_max = 0.5;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("reflection"));
}

}  // namespace
}  // namespace org::sim
