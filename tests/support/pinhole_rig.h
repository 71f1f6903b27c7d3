#pragma once

// The synthetic camera of the geometry tests: a 640x480 pinhole (f = 500 px,
// no distortion) on a robot base, `height` metres above the floor and pitched
// `pitch` radians down (sim::BaseFromCamera), with the ground plane its
// mount implies. Header-only; tests that use it link org_sim.

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/ground_homography.h"
#include "core/ground_plane.h"
#include "core/rigid3.h"
#include "sim/rig.h"

namespace org::testing {

struct PinholeRig {
  CameraModel camera;
  Rigid3 base_from_camera;
  GroundPlane ground;

  PinholeRig(double height, double pitch) : base_from_camera(sim::BaseFromCamera(height, pitch, 0.0)) {
    camera.width = 640;
    camera.height = 480;
    camera.fx = camera.fy = 500;
    camera.cx = 319.5;
    camera.cy = 239.5;
    ground = GroundPlaneFromExtrinsics(base_from_camera);
  }
  // Where a point of the odometry frame is seen from the base pose.
  Eigen::Vector2d See(const Rigid3& odom_from_base, const Eigen::Vector3d& p_in_odom) const {
    return camera.Project((odom_from_base * base_from_camera).Inverse() * p_in_odom);
  }
  // K dR K^-1 of the motion from t to s.
  Eigen::Matrix3d RotationHomography(const Rigid3& odom_t, const Rigid3& odom_s) const {
    const Rigid3 motion = RelativeCameraMotion(odom_t, odom_s, base_from_camera);
    return camera.K() * motion.RotationMatrix() * camera.K().inverse();
  }
};

}  // namespace org::testing
