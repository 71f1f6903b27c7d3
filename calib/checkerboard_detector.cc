#include "calib/checkerboard_detector.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::calib {

bool CheckerboardDetectorOptions::Check(std::string* why) const {
  if (!(border_margin_px >= 0)) {
    if (why) *why = "border_margin_px must be >= 0";
    return false;
  }
  return true;
}

TargetView DetectCheckerboard(const cv::Mat& image, const CalibrationTarget& target,
                              const CheckerboardDetectorOptions& options, const std::string& name) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("checkerboard detector options: " + why);
  if (target.type != TargetType::kCheckerboard) {
    throw Error("DetectCheckerboard needs a checkerboard target, got " + target.Describe());
  }
  ORG_CHECK(!image.empty()) << "empty image " << name;
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  TargetView view;
  view.name = name;
  view.image_width = gray.cols;
  view.image_height = gray.rows;
  const cv::Size pattern(target.checkerboard.target_cols, target.checkerboard.target_rows);
  int flags = 0;
  if (options.normalize_image) flags |= cv::CALIB_CB_NORMALIZE_IMAGE;
  if (options.exhaustive) flags |= cv::CALIB_CB_EXHAUSTIVE;
  if (options.accuracy) flags |= cv::CALIB_CB_ACCURACY;
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCornersSB(gray, pattern, corners, flags)) return view;
  if (static_cast<int>(corners.size()) != target.NumPoints()) return view;
  const double m = options.border_margin_px;
  for (const cv::Point2f& p : corners) {
    if (p.x < m || p.y < m || p.x > gray.cols - 1 - m || p.y > gray.rows - 1 - m) return view;
  }
  for (size_t i = 0; i < corners.size(); ++i) {
    CornerObservation obs;
    obs.id = static_cast<int>(i);
    obs.p_in_target = target.points[i];
    obs.pixel = Eigen::Vector2d(corners[i].x, corners[i].y);
    view.corners.push_back(obs);
  }
  return view;
}

}  // namespace org::calib
