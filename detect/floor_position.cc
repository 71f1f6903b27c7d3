#include "detect/floor_position.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace org::detect {

FloorPosition::FloorPosition(const CameraModel& camera, const GroundPlane& ground)
    : camera_(camera), normal_(ground.normal.normalized()), height_(ground.distance) {
  const std::string why = ground.Validate();
  ORG_CHECK(why.empty()) << "floor position: bad ground plane: " << why;
  foot_ = -height_ * normal_;
  const Eigen::Vector3d z(0, 0, 1);
  forward_ = z - z.dot(normal_) * normal_;
  ORG_CHECK(forward_.norm() > 1e-6) << "floor position: the camera looks straight at the floor";
  forward_.normalize();
  right_ = forward_.cross(normal_);
}

FloorPositionFeatures FloorPosition::Of(const cv::Rect& box) const {
  const Eigen::Vector2d bottom_centre(box.x + 0.5 * box.width, box.y + box.height);
  const Eigen::Vector3d ray = camera_.Unproject(bottom_centre);

  double distance = kMaxFloorDistance, range = kMaxFloorDistance;
  const double along_normal = normal_.dot(ray);
  if (along_normal < 0) {
    const Eigen::Vector3d on_floor = (-height_ / along_normal) * ray;
    const double forward = (on_floor - foot_).dot(forward_);
    if (forward < kMaxFloorDistance) {
      distance = std::max(0.0, forward);
      range = std::min(on_floor.norm(), kMaxFloorDistance);
    }
  }
  const Eigen::Vector3d laid = ray - along_normal * normal_;
  const double bearing = std::atan2(laid.dot(right_), laid.dot(forward_));
  return {static_cast<float>(distance), static_cast<float>(bearing),
          static_cast<float>(box.width * range / camera_.fx), static_cast<float>(box.height * range / camera_.fy)};
}

}  // namespace org::detect
