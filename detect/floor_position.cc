#include "detect/floor_position.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace org::detect {

std::optional<FloorFrame> FloorFrameOf(const GroundPlane& ground) {
  FloorFrame frame;
  frame.normal = ground.normal.normalized();
  frame.foot = -ground.distance * frame.normal;
  const Eigen::Vector3d z(0, 0, 1);
  frame.forward = z - z.dot(frame.normal) * frame.normal;
  if (frame.forward.norm() <= 1e-6) return std::nullopt;
  frame.forward.normalize();
  frame.right = frame.forward.cross(frame.normal);
  return frame;
}

FloorPosition::FloorPosition(const CameraModel& camera, const GroundPlane& ground)
    : camera_(camera), height_(ground.distance) {
  const std::string why = ground.Validate();
  ORG_CHECK(why.empty()) << "floor position: bad ground plane: " << why;
  const std::optional<FloorFrame> frame = FloorFrameOf(ground);
  ORG_CHECK(frame.has_value()) << "floor position: the camera looks straight at the floor";
  floor_ = *frame;
}

FloorPositionFeatures FloorPosition::Of(const cv::Rect& box) const {
  const Eigen::Vector2d bottom_centre(box.x + 0.5 * box.width, box.y + box.height);
  const Eigen::Vector3d ray = camera_.Unproject(bottom_centre);

  double distance = kMaxFloorDistance, range = kMaxFloorDistance;
  const double along_normal = floor_.normal.dot(ray);
  if (along_normal < 0) {
    const Eigen::Vector3d on_floor = (-height_ / along_normal) * ray;
    const double forward = (on_floor - floor_.foot).dot(floor_.forward);
    if (forward < kMaxFloorDistance) {
      distance = std::max(0.0, forward);
      range = std::min(on_floor.norm(), kMaxFloorDistance);
    }
  }
  const Eigen::Vector3d laid = ray - along_normal * floor_.normal;
  const double bearing = std::atan2(laid.dot(floor_.right), laid.dot(floor_.forward));
  return {static_cast<float>(distance), static_cast<float>(bearing),
          static_cast<float>(box.width * range / camera_.fx), static_cast<float>(box.height * range / camera_.fy)};
}

}  // namespace org::detect
