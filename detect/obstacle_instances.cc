#include "detect/obstacle_instances.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::detect {

bool InstanceOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(mask_threshold >= 0 && mask_threshold < 1)) return fail("instances.mask_threshold must be in [0, 1)");
  if (min_area_px < 0) return fail("instances.min_area_px must be >= 0");
  if (max_footprint_points < 2) return fail("instances.max_footprint_points must be >= 2");
  return true;
}

cv::Mat ThresholdMap(const cv::Mat& probability, float threshold) {
  ORG_CHECK(probability.type() == CV_32F) << "probability map must be CV_32F";
  cv::Mat mask;
  cv::compare(probability, threshold, mask, cv::CMP_GT);
  return mask;
}

namespace {
std::optional<Eigen::Vector2d> FloorPoint(const Eigen::Vector2d& pixel, const CameraModel& camera,
                                          const CalibrationBundle& calibration) {
  const Eigen::Vector3d ray = camera.Unproject(pixel);
  const std::optional<Eigen::Vector3d> p_in_cam = calibration.ground.IntersectRay(ray);
  if (!p_in_cam) return std::nullopt;
  const Eigen::Vector3d p_in_base = calibration.base_from_camera * *p_in_cam;
  return Eigen::Vector2d(p_in_base.x(), p_in_base.y());
}

CameraModel CameraForSize(const CalibrationBundle& calibration, cv::Size size) {
  if (calibration.camera.width == size.width && calibration.camera.height == size.height) {
    return calibration.camera;
  }
  return calibration.camera.Scaled(static_cast<double>(size.width) / calibration.camera.width);
}
}  // namespace

std::optional<Eigen::Vector2d> PixelToFloorInBase(const Eigen::Vector2d& pixel,
                                                  const CalibrationBundle& calibration) {
  return FloorPoint(pixel, calibration.camera, calibration);
}

std::vector<ObstacleInstance> ExtractInstances(const cv::Mat& mask, const cv::Mat& probability,
                                               const CalibrationBundle& calibration,
                                               const InstanceOptions& options) {
  ORG_CHECK(mask.type() == CV_8U) << "mask must be CV_8U";
  ORG_CHECK(probability.type() == CV_32F && probability.size() == mask.size()) << "map/mask size mismatch";
  const CameraModel camera = CameraForSize(calibration, mask.size());
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<ObstacleInstance> out;
  for (int id = 1; id < n; ++id) {
    ObstacleInstance inst;
    inst.box = cv::Rect(stats.at<int>(id, cv::CC_STAT_LEFT), stats.at<int>(id, cv::CC_STAT_TOP),
                        stats.at<int>(id, cv::CC_STAT_WIDTH), stats.at<int>(id, cv::CC_STAT_HEIGHT));
    inst.area_px = stats.at<int>(id, cv::CC_STAT_AREA);
    if (inst.area_px < options.min_area_px) continue;
    // Lowest pixel per column, score.
    std::vector<int> bottom(inst.box.width, -1);
    double sum = 0;
    for (int y = inst.box.y; y < inst.box.y + inst.box.height; ++y) {
      const int* l = labels.ptr<int>(y);
      const float* p = probability.ptr<float>(y);
      for (int x = inst.box.x; x < inst.box.x + inst.box.width; ++x) {
        if (l[x] != id) continue;
        bottom[x - inst.box.x] = y;
        inst.score = std::max(inst.score, p[x]);
        sum += p[x];
      }
    }
    inst.mean_probability = static_cast<float>(sum / std::max(1, inst.area_px));
    const int step = std::max(1, (inst.box.width + options.max_footprint_points - 1) / options.max_footprint_points);
    for (int c = 0; c < inst.box.width; ++c) {
      const bool last = c == inst.box.width - 1;
      if (bottom[c] < 0 || (c % step != 0 && !last)) continue;
      const auto floor = FloorPoint(Eigen::Vector2d(inst.box.x + c, bottom[c] + 0.5), camera, calibration);
      if (floor) inst.footprint_in_base.push_back(*floor);
    }
    if (!inst.footprint_in_base.empty()) {
      inst.footprint_valid = true;
      inst.bottom_left_in_base = inst.footprint_in_base.front();
      inst.bottom_right_in_base = inst.footprint_in_base.back();
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const auto& p : inst.footprint_in_base) c += p;
      inst.centre_in_base = c / static_cast<double>(inst.footprint_in_base.size());
      inst.distance_m = inst.centre_in_base.norm();
    }
    out.push_back(std::move(inst));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  return out;
}

}  // namespace org::detect
