// `org calib intrinsics` run as a command on a recording made by `org sim
// calib-intrinsics`: exit status, the camera-only bundle it writes (read back
// with core's CalibrationBundle::ReadCameraOnly) against ground_truth.json;
// and the bad inputs (a folder with no target, a target.yaml with the wrong
// rows): non-zero exit, a message that says what is wrong, no bundle.

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;

const char* kGrid = "target_type: aprilgrid\ntagCols: 6\ntagRows: 5\ntagSize: 0.04\ntagSpacing: 0.3\n";

class CalibIntrinsicsCli : public ::testing::Test {
 protected:
  // One recording for the suite: 10 views at 640 x 480.
  static void SetUpTestSuite() {
    dir_ = new org::testing::TestDir();
    ASSERT_FALSE(org::testing::OrgBinary().empty()) << "ORG_BINARY is not set (run through ctest)";
    WriteFileAtomic(dir_->path() / "target.yaml", kGrid);
    std::string out;
    const int rc = org::testing::RunCommand(
        org::testing::OrgBinary() + " -q sim calib-intrinsics --target " + (dir_->path() / "target.yaml").string() +
            " --out " + (dir_->path() / "rec").string() + " --views 10 --samples 2 --edge-samples 6 --seed 3",
        &out);
    ASSERT_EQ(rc, 0) << out;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Rec() { return dir_->path() / "rec"; }
  static org::testing::TestDir* dir_;
};
org::testing::TestDir* CalibIntrinsicsCli::dir_ = nullptr;

std::string Quote(const fs::path& p) { return "'" + p.string() + "'"; }

TEST_F(CalibIntrinsicsCli, CalibratesARecordingAndWritesACameraOnlyBundle) {
  org::testing::TestDir out;
  std::string log;
  const int rc = org::testing::RunCommand(org::testing::OrgBinary() + " calib intrinsics " + Quote(Rec() / "images") +
                                              " -t " + Quote(Rec() / "target.yaml") + " -o " +
                                              Quote(out / "calibration.yaml"),
                                          &log);
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("true RMS"), std::string::npos) << log;
  bool has_rig = true;
  const CalibrationBundle bundle = CalibrationBundle::ReadCameraOnly(out / "calibration.yaml", &has_rig);
  EXPECT_FALSE(has_rig);
  EXPECT_THROW(CalibrationBundle::Read(out / "calibration.yaml"), Error);  // no extrinsics yet
  std::ifstream in(Rec() / "ground_truth.json");
  const nlohmann::json truth = nlohmann::json::parse(in).at("camera");
  EXPECT_NEAR(bundle.camera.fx, truth.at("fx").get<double>(), 2e-3 * truth.at("fx").get<double>());
  EXPECT_NEAR(bundle.camera.fy, truth.at("fy").get<double>(), 2e-3 * truth.at("fy").get<double>());
  EXPECT_NEAR(bundle.camera.cx, truth.at("cx").get<double>(), 1.0);
  EXPECT_NEAR(bundle.camera.cy, truth.at("cy").get<double>(), 1.0);
  EXPECT_EQ(bundle.camera.width, truth.at("width").get<int>());
  EXPECT_TRUE(fs::exists(out / "intrinsics_report" / "reprojection_errors.png"));
}

TEST_F(CalibIntrinsicsCli, WrongTargetRowsIsAClearErrorAndWritesNothing) {
  org::testing::TestDir out;
  WriteFileAtomic(out / "target.yaml", "target_type: aprilgrid\ntagCols: 6\ntagRows: 2\ntagSize: 0.04\ntagSpacing: 0.3\n");
  std::string log;
  const int rc = org::testing::RunCommand(org::testing::OrgBinary() + " calib intrinsics " + Quote(Rec() / "images") +
                                              " -t " + Quote(out / "target.yaml") + " -o " +
                                              Quote(out / "calibration.yaml"),
                                          &log);
  EXPECT_NE(rc, 0) << log;
  EXPECT_NE(log.find("tagRows or tagCols"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out / "calibration.yaml"));
}

TEST(CalibIntrinsicsCliBadInput, FolderWithoutTargetIsAClearErrorAndWritesNothing) {
  ASSERT_FALSE(org::testing::OrgBinary().empty()) << "ORG_BINARY is not set (run through ctest)";
  org::testing::TestDir dir;
  WriteFileAtomic(dir / "target.yaml", kGrid);
  for (int i = 0; i < 3; ++i) {
    cv::Mat img(240, 320, CV_8UC1, cv::Scalar(40 * i + 50));
    cv::rectangle(img, {60 + 10 * i, 60}, {160, 150}, cv::Scalar(255), -1);
    WriteImageAtomic(dir / "images" / ("img" + std::to_string(i) + ".png"), img);
  }
  std::string log;
  const int rc = org::testing::RunCommand(org::testing::OrgBinary() + " calib intrinsics " + Quote(dir / "images") +
                                              " -t " + Quote(dir / "target.yaml") + " -o " +
                                              Quote(dir / "calibration.yaml"),
                                          &log);
  EXPECT_NE(rc, 0) << log;
  EXPECT_NE(log.find("no calibration target"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "calibration.yaml"));
  EXPECT_FALSE(fs::exists(dir / "intrinsics_report"));
}

}  // namespace
}  // namespace org::calib
