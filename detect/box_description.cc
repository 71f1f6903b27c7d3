#include "detect/box_description.h"

namespace org::detect {

BoxDescriber::BoxDescriber(const cv::Mat& work_bgr, const cv::Mat& edge_strength,
                           const std::vector<PointParallax>& parallax, const CameraModel& camera,
                           const GroundPlane* ground, bool has_pair, double work_from_full)
    : work_size_(work_bgr.size()),
      work_from_full_(work_from_full),
      has_pair_(has_pair),
      extractor_(work_bgr, edge_strength),
      geometry_(parallax, work_bgr.size()) {
  if (ground) {
    camera_height_ = ground->distance;
    floor_.emplace(camera, *ground);
  }
}

ScoredBox BoxDescriber::Describe(const cv::Rect2f& box, float objectness) const {
  ScoredBox b;
  b.work_box = ToPixelRect(box, work_size_);
  if (b.work_box.area() <= 0) return b;
  const double f = work_from_full_;
  b.box = cv::Rect2f(static_cast<float>(b.work_box.x / f), static_cast<float>(b.work_box.y / f),
                     static_cast<float>(b.work_box.width / f), static_cast<float>(b.work_box.height / f));
  b.objectness = objectness;
  b.features = extractor_.Appearance(b.work_box, objectness);
  if (floor_) {
    const FloorPositionFeatures at = floor_->Of(b.work_box);
    std::copy(at.begin(), at.end(), b.features.begin() + kFirstFloorPositionFeature);
  }
  if (has_pair_) {
    b.geometry = geometry_.Of(b.work_box);
    b.features[kFeatureHomographyError] = b.geometry.homography_error;
    b.features[kFeatureDeviationAngle] = b.geometry.deviation_angle;
    if (camera_height_) b.features[kFeatureParallaxHeight] = ParallaxHeight(b.geometry.parallax_ratio, *camera_height_);
  }
  return b;
}

}  // namespace org::detect
