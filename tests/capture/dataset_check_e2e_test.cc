// `org dataset check` and `org dataset info` end to end: a small dataset
// written with SequenceWriter, damaged in several ways.

#include "capture/dataset/dataset_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "capture/dataset/sequence.h"
#include "capture/dataset/wheel_angles.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

const cv::Size kSize(32, 24);
const SequenceId kA{"train", "01_Hall", "001"};
const SequenceId kB{"test", "02_Lab", "003"};

void WriteCalibration(const fs::path& root) {
  CalibrationBundle b;
  b.camera.width = kSize.width;
  b.camera.height = kSize.height;
  b.camera.fx = b.camera.fy = 30;
  b.camera.cx = 15.5;
  b.camera.cy = 11.5;
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  b.base_from_camera = Rigid3(r, Eigen::Vector3d(0, 0, 0.4));
  b.ground = GroundPlaneFromExtrinsics(b.base_from_camera);
  b.Write(root / "calibration.yaml");
}

void WriteTestSequence(const fs::path& root, const SequenceId& id, int frames, std::vector<int> labelled) {
  SequenceWriter w(root, id);
  for (int i = 1; i <= frames; ++i) {
    OdometryRecord o;
    o.time = 10 + 0.1 * i;
    o.odom_from_base = PlanarPose(0.05 * i, 0, 0.01 * i);
    cv::Mat label;
    if (std::count(labelled.begin(), labelled.end(), i)) label = cv::Mat(kSize, CV_8UC1, cv::Scalar(kLabelFloor));
    w.AddFrame(cv::Mat(kSize, CV_8UC3, cv::Scalar(i * 20, 100, 50)), o, {"", o.time + 0.001, o.time}, label);
  }
  w.Finish();
}

void BuildDataset(const fs::path& root) {
  WriteCalibration(root);
  WriteTestSequence(root, kA, 5, {3});
  WriteTestSequence(root, kB, 6, {2, 4});
}

std::string Line(const fs::path& path, int n) {
  std::istringstream in(ReadTextFile(path));
  std::string line;
  for (int i = 0; i < n; ++i) std::getline(in, line);
  return line;
}

void ReplaceLine(const fs::path& path, int n, const std::string& text) {
  std::istringstream in(ReadTextFile(path));
  std::string out, line;
  for (int i = 1; std::getline(in, line); ++i) out += (i == n ? text : line) + "\n";
  WriteFileAtomic(path, out);
}

// Replaces the `column`-th whitespace-separated field (0-based) of line n.
void ReplaceField(const fs::path& path, int n, int column, const std::string& value) {
  std::istringstream fields(Line(path, n));
  std::vector<std::string> f;
  std::string s;
  while (fields >> s) f.push_back(s);
  f[column] = value;
  std::string joined;
  for (const auto& x : f) joined += (joined.empty() ? "" : " ") + x;
  ReplaceLine(path, n, joined);
}

std::string Org(const std::string& args, int* status) {
  std::string output;
  *status = testing::RunCommand(testing::OrgBinary() + " " + args, &output);
  return output;
}

class DatasetCheckE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(testing::OrgBinary().empty()) << "ORG_BINARY is not set (run through ctest)";
    BuildDataset(dir_.path() / "clean");
    BuildDataset(dir_.path() / "damaged");
    root_ = dir_.path() / "damaged";
  }
  testing::TestDir dir_;
  fs::path root_;
};

TEST_F(DatasetCheckE2E, CleanDatasetPasses) {
  DatasetCheckOptions options;
  options.progress.quiet = true;
  const DatasetCheckReport report = RunDatasetCheckImpl({dir_.path() / "clean"}, options);
  EXPECT_TRUE(report.ok()) << ::testing::PrintToString(report.problems);
  EXPECT_EQ(report.sequences, 2u);
  EXPECT_EQ(report.images, 11u);
  EXPECT_EQ(report.labels, 3u);
  EXPECT_EQ(report.text_files, 5u);
  int status = 0;
  const std::string out = Org("dataset check " + (dir_.path() / "clean").string(), &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_THAT(out, HasSubstr("checked 1 root, 2 sequences, 11 images, 3 labels, 5 text files: no problems"));
}

TEST_F(DatasetCheckE2E, DamagedCopyListsEveryDamage) {
  const SequencePaths a{root_, kA}, b{root_, kB};
  // 1. deleted image
  fs::remove(a.ImagePath(2));
  // 2. truncated odometry row (line 1 is the header: frame 4 is line 5)
  const std::string row = Line(a.OdometryPath(), 5);
  ReplaceLine(a.OdometryPath(), 5, row.substr(0, row.size() / 2));
  // 3. NaN, 4. non-unit quaternion (qw is field 8)
  ReplaceField(b.OdometryPath(), 3, 3, "nan");
  ReplaceField(b.OdometryPath(), 5, 8, "1.5");
  // 5. wrong-size label, 6. label with 3 channels
  WriteImageAtomic(a.LabelPath(3), cv::Mat(10, 10, CV_8UC1, cv::Scalar(1)));
  WriteImageAtomic(b.LabelPath(4), cv::Mat(kSize, CV_8UC3, cv::Scalar(1, 1, 1)));
  // 7. bad calibration normal
  std::string calib = ReadTextFile(root_ / "calibration.yaml");
  const size_t at = calib.find("normal: [");
  ASSERT_NE(at, std::string::npos);
  calib.replace(at, calib.find(']', at) - at + 1, "normal: [0, -0.5, 0.5]");
  WriteFileAtomic(root_ / "calibration.yaml", calib);
  // 8. an image of the wrong size
  WriteImageAtomic(b.ImagePath(6), cv::Mat(20, 20, CV_8UC3, cv::Scalar(0, 0, 0)));

  int status = 0;
  const std::string out = Org("dataset check " + root_.string(), &status);
  EXPECT_EQ(status, 1) << out;
  const std::string odom_a = a.OdometryPath().string(), odom_b = b.OdometryPath().string();
  EXPECT_THAT(out, HasSubstr(odom_a + ":3: row for frame '01_Hall_001_0000002' but its image "
                             "01_Hall_001_0000002_image.png is missing"));
  EXPECT_THAT(out, HasSubstr(odom_a + ":5: expected 15 columns"));
  EXPECT_THAT(out, HasSubstr(odom_b + ":3: column 4 (y): expected a finite number, got 'nan'"));
  EXPECT_THAT(out, HasSubstr(odom_b + ":5: expected a unit quaternion"));
  EXPECT_THAT(out, HasSubstr(a.LabelPath(3).string() + ": label is 10x10 but its image is 32x24"));
  EXPECT_THAT(out, HasSubstr(b.LabelPath(4).string() + ": expected an 8-bit single-channel label PNG"));
  EXPECT_THAT(out, HasSubstr((root_ / "calibration.yaml").string() + ":"));
  EXPECT_THAT(out, HasSubstr("key 'ground.normal': expected a unit vector"));
  EXPECT_THAT(out, HasSubstr(b.ImagePath(6).string() + ": image is 20x20, expected 32x24"));
  // The timestamp file of A still names frame 2: that is a problem too.
  EXPECT_THAT(out, HasSubstr(a.TimestampPath().string() + ":3: row for frame '01_Hall_001_0000002'"));
  EXPECT_THAT(out, HasSubstr(": 9 problems"));
  // The clean copy is still clean, also when both roots are checked together.
  const std::string both = Org("dataset check --quick " + (dir_.path() / "clean").string() + " " + root_.string(), &status);
  EXPECT_EQ(status, 1);
  EXPECT_THAT(both, HasSubstr("checked 2 roots, 4 sequences"));
  EXPECT_THAT(both, Not(HasSubstr((dir_.path() / "clean" / "image").string())));
}

// The optional wheel-angle file: checked like the odometry when present (a
// clean one counts as a text file), never required.
TEST_F(DatasetCheckE2E, WheelAngleFileIsCheckedWhenPresent) {
  const SequencePaths a{dir_.path() / "clean", kA};
  const Sequence seq = Sequence::Open(a.root, kA);
  std::vector<WheelAngleRecord> rows;
  for (const Frame& f : seq.frames()) rows.push_back({f.name, f.odometry.time, 0.1 * rows.size(), -0.1 * rows.size()});
  WriteWheelAnglesFile(WheelAnglesPath(a), rows);
  DatasetCheckOptions options;
  options.progress.quiet = true;
  DatasetCheckReport report = RunDatasetCheckImpl({a.root}, options);
  EXPECT_TRUE(report.ok()) << ::testing::PrintToString(report.problems);
  EXPECT_EQ(report.text_files, 6u);

  rows.pop_back();  // the last image has no row
  WriteWheelAnglesFile(WheelAnglesPath(a), rows);
  report = RunDatasetCheckImpl({a.root}, options);
  ASSERT_EQ(report.problems.size(), 1u) << ::testing::PrintToString(report.problems);
  EXPECT_THAT(report.problems[0], HasSubstr(WheelAnglesPath(a).string() + ": no wheel-angle row for image"));

  ReplaceLine(WheelAnglesPath(a), 3, "01_Hall_001_0000002 0.1 0.2");
  report = RunDatasetCheckImpl({a.root}, options);
  ASSERT_FALSE(report.problems.empty());
  EXPECT_THAT(report.problems[0], HasSubstr(WheelAnglesPath(a).string() + ":3: expected 4 columns"));
}

TEST_F(DatasetCheckE2E, InfoPrintsTheTable) {
  DatasetInfoOptions options;
  options.progress.quiet = true;
  const DatasetInfo info = RunDatasetInfoImpl({dir_.path() / "clean"}, options);
  ASSERT_TRUE(info.ok());
  ASSERT_EQ(info.sequences.size(), 2u);
  EXPECT_EQ(info.sequences[0].id, kB);  // test sorts before train
  EXPECT_EQ(info.sequences[0].frames, 6u);
  EXPECT_EQ(info.sequences[0].labelled, 2u);
  EXPECT_NEAR(info.sequences[0].distance_m, 0.25, 1e-12);
  EXPECT_NEAR(info.sequences[0].duration_s, 0.5, 1e-12);
  EXPECT_EQ(info.sequences[0].image_size, kSize);

  int status = 0;
  const std::string out = Org("dataset info " + (dir_.path() / "clean").string(), &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_THAT(out, HasSubstr("split  scene"));
  EXPECT_THAT(out, ::testing::ContainsRegex("train +01_Hall +001 +5 +1 +0\\.20 +0\\.4 +32x24"));
  EXPECT_THAT(out, ::testing::ContainsRegex("total +2 seqs +11 +3 +0\\.45 +0\\.9 +32x24"));
  // A sequence folder selects one sequence.
  const std::string one = Org("dataset info " + (dir_.path() / "clean/image/train/01_Hall/001").string(), &status);
  EXPECT_EQ(status, 0) << one;
  EXPECT_THAT(one, ::testing::ContainsRegex("total +1 seq +5 "));
  // A broken sequence: exit 1, the others still listed.
  fs::remove(SequencePaths{root_, kA}.ImagePath(5));
  const std::string broken = Org("dataset info " + root_.string(), &status);
  EXPECT_EQ(status, 1) << broken;
  EXPECT_THAT(broken, HasSubstr("train/01_Hall/001: "));
  EXPECT_THAT(broken, ::testing::ContainsRegex("test +02_Lab +003 +6"));
}

}  // namespace
}  // namespace org
