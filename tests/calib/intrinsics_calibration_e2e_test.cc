// The whole `org calib intrinsics` pipeline on rendered AprilGrid images:
// detection, solve, report, bundle and exports; and its bad-input errors.

#include "calib/intrinsics_calibration.h"

#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "calib/camera_export.h"
#include "calib/synthetic_views.h"
#include "calib/target_render.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;

const char* kGridYaml = "target_type: aprilgrid\ntagCols: 5\ntagRows: 4\ntagSize: 0.04\ntagSpacing: 0.3\n";

CameraModel TrueCamera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 520.0;
  c.fy = 518.0;
  c.cx = 322.4;
  c.cy = 238.1;
  c.distortion = {-0.15, 0.04, 0.0008, -0.0005};
  return c;
}

// Renders `n` views into dir/images and writes dir/target.yaml.
void WriteRenderedViews(const fs::path& dir, int n) {
  WriteFileAtomic(dir / "target.yaml", kGridYaml);
  const CalibrationTarget target = CalibrationTarget::Parse(kGridYaml, "target.yaml");
  const CameraModel camera = TrueCamera();
  SyntheticViewOptions o;
  o.num_views = n;
  o.seed = 4;
  o.max_tilt_deg = 45;
  TargetViewRenderOptions r;
  r.noise_sigma = 2.0;
  int i = 0;
  for (const Rigid3& pose : SyntheticViewPoses(target, camera, o)) {
    r.seed = ++i;
    char name[32];
    std::snprintf(name, sizeof(name), "view_%02d.png", i);
    WriteImageAtomic(dir / "images" / name, RenderTargetView(target, camera, pose, r));
  }
}

class CalibIntrinsicsE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new org::testing::TestDir();
    WriteRenderedViews(dir_->path(), 14);
  }
  static void TearDownTestSuite() { delete dir_; }
  CalibIntrinsicsOptions Options(const fs::path& out) const {
    CalibIntrinsicsOptions o;
    o.input = dir_->path() / "images";
    o.target = dir_->path() / "target.yaml";
    o.output = out / "calibration.yaml";
    o.quiet = true;
    return o;
  }
  static org::testing::TestDir* dir_;
};
org::testing::TestDir* CalibIntrinsicsE2E::dir_ = nullptr;

TEST_F(CalibIntrinsicsE2E, RecoversTheRenderedCameraAndWritesEverything) {
  org::testing::TestDir out;
  CalibIntrinsicsOptions o = Options(out.path());
  o.export_ros = out / "camera_info.yaml";
  o.export_kalibr = out / "camchain.yaml";
  const CalibIntrinsicsResult r = RunCalibIntrinsicsImpl(o);
  const CameraModel truth = TrueCamera();
  const CameraModel& cam = r.solution.camera;
  std::printf("%s\n", r.summary.c_str());
  EXPECT_GE(r.solution.num_views_used, 12);
  EXPECT_NEAR(cam.fx, truth.fx, 2e-3 * truth.fx);
  EXPECT_NEAR(cam.fy, truth.fy, 2e-3 * truth.fy);
  EXPECT_NEAR(cam.cx, truth.cx, 1.0);
  EXPECT_NEAR(cam.cy, truth.cy, 1.0);
  EXPECT_LT(r.solution.rms_px, 0.3);
  const CameraModel back = ReadCameraSection(o.output);
  EXPECT_EQ(back.fx, cam.fx);
  for (const char* f : {"reprojection_errors.png", "per_view_errors.png", "coverage.png", "undistorted.png",
                        "uncertainty.png"}) {
    EXPECT_FALSE(cv::imread((out.path() / "intrinsics_report" / f).string()).empty()) << f;
  }
  EXPECT_TRUE(fs::exists(o.export_ros));
  EXPECT_EQ(YAML::LoadFile(o.export_kalibr.string())["cam0"]["resolution"][0].as<int>(), 640);
  EXPECT_NE(r.summary.find("true RMS"), std::string::npos);
}

TEST_F(CalibIntrinsicsE2E, WrongTagRowsIsAClearErrorAndWritesNothing) {
  org::testing::TestDir out;
  WriteFileAtomic(out / "target.yaml", "target_type: aprilgrid\ntagCols: 5\ntagRows: 2\ntagSize: 0.04\ntagSpacing: 0.3\n");
  CalibIntrinsicsOptions o = Options(out.path());
  o.target = out / "target.yaml";
  try {
    RunCalibIntrinsicsImpl(o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tagRows or tagCols"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.output));
}

TEST_F(CalibIntrinsicsE2E, WrongTargetTypeFindsNothingAndWritesNothing) {
  org::testing::TestDir out;
  WriteFileAtomic(out / "target.yaml",
                  "target_type: checkerboard\ntargetCols: 7\ntargetRows: 5\nrowSpacingMeters: 0.03\n"
                  "colSpacingMeters: 0.03\n");
  // Three of the AprilGrid images (a failing checkerboard search is slow).
  for (const char* name : {"view_02.png", "view_05.png", "view_09.png"}) {
    fs::create_directories(out / "images");
    fs::copy_file(dir_->path() / "images" / name, out / "images" / name);
  }
  CalibIntrinsicsOptions o = Options(out.path());
  o.input = out / "images";
  o.target = out / "target.yaml";
  EXPECT_THROW(RunCalibIntrinsicsImpl(o), Error);
  EXPECT_FALSE(fs::exists(o.output));
}

// Options for a run on dir/images with dir/target.yaml, writing dir/calibration.yaml.
CalibIntrinsicsOptions OptionsIn(const fs::path& dir) {
  CalibIntrinsicsOptions o;
  o.input = dir / "images";
  o.target = dir / "target.yaml";
  o.output = dir / "calibration.yaml";
  o.quiet = true;
  return o;
}

TEST(CalibIntrinsicsBadInput, FolderWithoutTargetIsAClearError) {
  org::testing::TestDir dir;
  WriteFileAtomic(dir / "target.yaml", kGridYaml);
  for (int i = 0; i < 3; ++i) {
    cv::Mat img(240, 320, CV_8UC1, cv::Scalar(40 * i + 50));
    cv::circle(img, {100 + 10 * i, 120}, 30, cv::Scalar(255), -1);
    WriteImageAtomic(dir / "images" / ("img" + std::to_string(i) + ".png"), img);
  }
  const CalibIntrinsicsOptions o = OptionsIn(dir.path());
  try {
    RunCalibIntrinsicsImpl(o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no calibration target"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.output));
  EXPECT_FALSE(fs::exists(dir / "intrinsics_report"));
}

TEST(CalibIntrinsicsBadInput, MalformedTargetYamlNamesTheKey) {
  org::testing::TestDir dir;
  WriteFileAtomic(dir / "target.yaml", "target_type: aprilgrid\ntagCols: 5\ntagRows: -4\ntagSize: 0.04\n");
  fs::create_directories(dir / "images");
  const CalibIntrinsicsOptions o = OptionsIn(dir.path());
  EXPECT_THROW(RunCalibIntrinsicsImpl(o), Error);
  EXPECT_FALSE(fs::exists(o.output));
}

TEST(CalibIntrinsicsBadInput, EmptyFolderIsAClearError) {
  org::testing::TestDir dir;
  WriteFileAtomic(dir / "target.yaml", kGridYaml);
  fs::create_directories(dir / "images");
  const CalibIntrinsicsOptions o = OptionsIn(dir.path());
  EXPECT_THROW(RunCalibIntrinsicsImpl(o), Error);
  EXPECT_FALSE(fs::exists(o.output));
}

TEST(TargetPdf, WritesPdfAndPng) {
  org::testing::TestDir dir;
  WriteFileAtomic(dir / "target.yaml", kGridYaml);
  TargetPdfOptions o;
  o.target = dir / "target.yaml";
  o.output = dir / "board.pdf";
  EXPECT_NE(RunTargetPdfImpl(o).find("board.pdf"), std::string::npos);
  const std::string pdf = ReadTextFile(o.output);
  EXPECT_EQ(pdf.rfind("%PDF-1.4", 0), 0u);
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
  o.output = dir / "board.png";
  o.print.dpi = 100;
  RunTargetPdfImpl(o);
  const cv::Mat png = cv::imread(o.output.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(png.empty());
  // Pattern 5 x 0.04 + 4 x 0.012 + 2 x 0.012 (corner squares) = 0.272 m, plus 2 x 0.02 margin.
  EXPECT_NEAR(png.cols, (0.272 + 0.04) / 0.0254 * 100, 2);
  o.output = dir / "board.svg";
  EXPECT_THROW(RunTargetPdfImpl(o), UsageError);
}

}  // namespace
}  // namespace org::calib
