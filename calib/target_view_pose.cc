#include "calib/target_view_pose.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace org::calib {

std::optional<Rigid3> EstimateCameraFromTarget(const CameraModel& camera, const TargetView& view,
                                               const std::optional<Rigid3>& guess) {
  if (view.corners.size() < 4) return std::nullopt;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> normalized;
  for (const CornerObservation& c : view.corners) {
    object.emplace_back(c.p_in_target.x(), c.p_in_target.y(), c.p_in_target.z());
    const Eigen::Vector3d ray = camera.Unproject(c.pixel);
    normalized.emplace_back(ray.x(), ray.y());
  }
  const cv::Mat identity = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat rvec, tvec;
  bool use_guess = false;
  if (guess) {
    const Eigen::AngleAxisd aa(guess->rotation);
    const Eigen::Vector3d v = aa.angle() * aa.axis();
    rvec = (cv::Mat_<double>(3, 1) << v.x(), v.y(), v.z());
    tvec = (cv::Mat_<double>(3, 1) << guess->translation.x(), guess->translation.y(), guess->translation.z());
    use_guess = true;
  }
  bool ok = false;
  try {
    ok = cv::solvePnP(object, normalized, identity, cv::noArray(), rvec, tvec, use_guess, cv::SOLVEPNP_ITERATIVE);
    if (ok) cv::solvePnPRefineLM(object, normalized, identity, cv::noArray(), rvec, tvec);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!ok) return std::nullopt;
  const Eigen::Vector3d v(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!v.allFinite() || !t.allFinite() || t.z() <= 0) return std::nullopt;
  const double angle = v.norm();
  const Eigen::Quaterniond q =
      angle < 1e-15 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
  return Rigid3(q, t);
}

double ViewReprojectionRms(const CameraModel& camera, const TargetView& view, const Rigid3& camera_from_target) {
  if (view.corners.empty()) return 0.0;
  double sum = 0.0;
  for (const CornerObservation& c : view.corners) {
    sum += (camera.Project(camera_from_target * c.p_in_target) - c.pixel).squaredNorm();
  }
  return std::sqrt(sum / view.corners.size());
}

}  // namespace org::calib
