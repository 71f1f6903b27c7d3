#include "sim/rig.h"

#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/ground_plane.h"

namespace org::sim {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

bool RigOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 16 || height < 16 || width > 8192 || height > 8192) return fail("image size must be 16..8192 px");
  if (distortion != "none" && distortion != "radtan" && distortion != "equidistant")
    return fail("distortion must be none, radtan or equidistant, got '" + distortion + "'");
  if (!(min_fov_deg > 10 && max_fov_deg >= min_fov_deg && max_fov_deg < 150)) return fail("need 10 < min_fov <= max_fov < 150 deg");
  if (!(min_height > 0.05 && max_height >= min_height)) return fail("need 0.05 < min_height <= max_height");
  if (!(min_pitch_deg >= 0 && max_pitch_deg >= min_pitch_deg && max_pitch_deg < 80)) return fail("need 0 <= min_pitch <= max_pitch < 80 deg");
  if (!(max_roll_deg >= 0 && max_roll_deg < 30)) return fail("max_roll must be in [0, 30) deg");
  return true;
}

Rigid3 BaseFromCamera(double height, double pitch, double roll, double forward) {
  Eigen::Matrix3d r0;
  r0.col(0) = Eigen::Vector3d(0, -1, 0);
  r0.col(1) = Eigen::Vector3d(0, 0, -1);
  r0.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Matrix3d r = r0 * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3(r, Eigen::Vector3d(forward, 0, height));
}

CalibrationBundle MakeRigBundle(const CameraModel& camera, const Rigid3& base_from_camera) {
  CalibrationBundle bundle;
  bundle.camera = camera;
  bundle.base_from_camera = base_from_camera;
  bundle.ground = GroundPlaneFromExtrinsics(base_from_camera);
  bundle.odometry = WheelOdometryParams();
  return bundle;
}

CameraModel MakeCamera(int width, int height, double hfov, const std::string& distortion, SimRng& rng) {
  CameraModel cam;
  cam.width = width;
  cam.height = height;
  cam.fx = 0.5 * width / std::tan(0.5 * hfov);
  cam.fy = cam.fx * rng.Uniform(0.998, 1.002);
  cam.cx = 0.5 * (width - 1) + rng.Uniform(-0.01, 0.01) * width;
  cam.cy = 0.5 * (height - 1) + rng.Uniform(-0.01, 0.01) * height;
  if (distortion == "radtan") {
    cam.type = CameraModelType::kPinholeRadtan;
    cam.distortion = {rng.Uniform(-0.12, -0.03), rng.Uniform(0.0, 0.03), rng.Uniform(-5e-4, 5e-4),
                      rng.Uniform(-5e-4, 5e-4), 0.0};
  } else if (distortion == "equidistant") {
    cam.type = CameraModelType::kPinholeEquidistant;
    cam.distortion = {rng.Uniform(-0.03, 0.03), rng.Uniform(-0.01, 0.01), rng.Uniform(-0.003, 0.003),
                      rng.Uniform(-0.001, 0.001)};
  } else {
    ORG_CHECK(distortion == "none") << "distortion '" << distortion << "'";
    cam.type = CameraModelType::kPinholeRadtan;
  }
  return cam;
}

CalibrationBundle GenerateRig(const RigOptions& options, SimRng& rng) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  const double hfov = rng.Uniform(options.min_fov_deg, options.max_fov_deg) * kDeg;
  const CameraModel cam = MakeCamera(options.width, options.height, hfov, options.distortion, rng);
  const double h = rng.Uniform(options.min_height, options.max_height);
  const double pitch = rng.Uniform(options.min_pitch_deg, options.max_pitch_deg) * kDeg;
  const double roll = rng.Uniform(-options.max_roll_deg, options.max_roll_deg) * kDeg;
  return MakeRigBundle(cam, BaseFromCamera(h, pitch, roll, options.forward));
}

double HorizontalFov(const CameraModel& camera) { return 2.0 * std::atan(0.5 * camera.width / camera.fx); }

}  // namespace org::sim
