// Ours against cv::calibrateCamera on the same detected corners of OpenCV's
// sample chessboards (Debian package opencv-doc, 9x6 inner corners).

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calib/checkerboard_detector.h"
#include "calib/intrinsics_solver.h"
#include "core/logging.h"

namespace org::calib {
namespace {

const char* kDataDir = "/usr/share/doc/opencv-doc/examples/data";

struct Sample {
  std::vector<TargetView> views;
  int width = 0, height = 0;
};

Sample LoadSample() {
  CheckerboardParams p;
  p.target_cols = 9;
  p.target_rows = 6;
  p.row_spacing = p.col_spacing = 0.025;
  const CalibrationTarget target = CalibrationTarget::Checkerboard(p);
  Sample s;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "left%02d.jpg", i);
    const std::filesystem::path path = std::filesystem::path(kDataDir) / name;
    if (!std::filesystem::exists(path)) continue;  // the package has no left10.jpg
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) continue;
    s.width = image.cols;
    s.height = image.rows;
    TargetView view = DetectCheckerboard(image, target, {}, name);
    if (!view.corners.empty()) s.views.push_back(view);
  }
  return s;
}

struct OpenCvResult {
  cv::Mat k, dist;
  double rms = 0;
  std::vector<double> per_view_rms;
};

OpenCvResult RunOpenCv(const Sample& s) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const TargetView& v : s.views) {
    object.emplace_back();
    image.emplace_back();
    for (const CornerObservation& c : v.corners) {
      object.back().emplace_back(c.p_in_target.x(), c.p_in_target.y(), c.p_in_target.z());
      image.back().emplace_back(c.pixel.x(), c.pixel.y());
    }
  }
  OpenCvResult r;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intr, std_extr, per_view;
  r.rms = cv::calibrateCamera(object, image, cv::Size(s.width, s.height), r.k, r.dist, rvecs, tvecs, std_intr,
                              std_extr, per_view, 0,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  for (int i = 0; i < per_view.rows; ++i) r.per_view_rms.push_back(per_view.at<double>(i));
  return r;
}

class OpenCvComparison : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sample_ = new Sample(LoadSample());
  }
  static void TearDownTestSuite() { delete sample_; }
  static Sample* sample_;
};
Sample* OpenCvComparison::sample_ = nullptr;

TEST_F(OpenCvComparison, SameObjectiveGivesSameResult) {
  if (sample_->views.empty()) GTEST_SKIP() << "opencv-doc sample images not installed (" << kDataDir << ")";
  ASSERT_GE(sample_->views.size(), 10u);
  const OpenCvResult cv_result = RunOpenCv(*sample_);
  IntrinsicsSolverOptions o;
  o.radtan_k3 = true;
  o.loss = RobustLoss::kNone;
  o.reject_outliers = false;
  const IntrinsicsSolution ours = SolveIntrinsics(sample_->views, sample_->width, sample_->height, o);
  const double cv_k[4] = {cv_result.k.at<double>(0, 0), cv_result.k.at<double>(1, 1), cv_result.k.at<double>(0, 2),
                          cv_result.k.at<double>(1, 2)};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(ours.parameters[i], cv_k[i], 1e-3 * cv_k[i]) << ours.parameter_names[i];
  }
  EXPECT_NEAR(ours.rms_px, cv_result.rms, 0.005);
  std::printf("views %zu  OpenCV: fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f px\n", sample_->views.size(), cv_k[0],
              cv_k[1], cv_k[2], cv_k[3], cv_result.rms);
  std::printf("           ours: fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f px (sigma fx %.3f cx %.3f)\n",
              ours.parameters[0], ours.parameters[1], ours.parameters[2], ours.parameters[3], ours.rms_px,
              ours.sigmas.empty() ? 0.0 : ours.sigmas[0], ours.sigmas.empty() ? 0.0 : ours.sigmas[2]);
  for (size_t v = 0; v < ours.views.size() && v < cv_result.per_view_rms.size(); ++v) {
    EXPECT_NEAR(ours.views[v].rms_px, cv_result.per_view_rms[v], 0.01) << ours.views[v].name;
  }
}

TEST_F(OpenCvComparison, RobustSolveReportsWhatItDropped) {
  if (sample_->views.empty()) GTEST_SKIP() << "opencv-doc sample images not installed";
  const OpenCvResult cv_result = RunOpenCv(*sample_);
  IntrinsicsSolverOptions o;
  o.radtan_k3 = true;
  const IntrinsicsSolution ours = SolveIntrinsics(sample_->views, sample_->width, sample_->height, o);
  std::printf("robust+rejection: fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f px (inliers), rejected %d of %d corners\n",
              ours.parameters[0], ours.parameters[1], ours.parameters[2], ours.parameters[3], ours.rms_px,
              ours.num_rejected, ours.num_corners);
  for (size_t v = 0; v < ours.views.size(); ++v) {
    std::printf("  %-10s ours %.3f px (%d rejected)  OpenCV %.3f px\n", ours.views[v].name.c_str(),
                ours.views[v].rms_px, ours.views[v].num_rejected,
                v < cv_result.per_view_rms.size() ? cv_result.per_view_rms[v] : -1.0);
  }
  // Still close to OpenCV's (the sample is clean apart from a few corners).
  EXPECT_NEAR(ours.parameters[0], cv_result.k.at<double>(0, 0), 0.02 * cv_result.k.at<double>(0, 0));
  EXPECT_LE(ours.rms_px, cv_result.rms + 1e-6);
  EXPECT_LT(ours.num_rejected, ours.num_corners / 10);
}

}  // namespace
}  // namespace org::calib
