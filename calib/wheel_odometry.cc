#include "calib/wheel_odometry.h"

#include <cmath>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/yaml_fields.h"

namespace org::calib {

Rigid3 IntegrateDiffDrive(const WheelOdometryParams& params, const std::vector<Eigen::Vector2d>& steps) {
  double x, y, th;
  IntegrateDiffDrive(params.wheel_radius_left, params.wheel_radius_right, params.wheel_base, steps, &x, &y, &th);
  return PlanarPose(x, y, th);
}

}  // namespace org::calib
