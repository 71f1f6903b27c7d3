#pragma once

// The ground homography between two frames (formats.md s.4, paper eq. 2).
//
// For the current frame t and an earlier frame s with camera poses
// odom_from_cam_t and odom_from_cam_s, let
//   cam_s_from_cam_t = inv(odom_from_cam_s) * odom_from_cam_t = [dR | dt].
// A floor point X in camera t (n . X + d = 0) is seen in camera s at
// dR X + dt = (dR - dt n^T / d) X, so in undistorted pixels
//
//   x_s ~ H x_t,   H = K (dR - dt n^T / d) K^-1.
//
// This is the geometric correspondence g = H x of the paper. A point off the
// floor lands at a = g + rho (g - e_s) with e_s = K dt the epipole of camera
// t in image s; rho < 0 above the floor and rho > 0 below it (a reflection).

#include <Eigen/Core>

#include "core/ground_plane.h"
#include "core/rigid3.h"

namespace org {

// H mapping undistorted pixels of frame t to frame s.
Eigen::Matrix3d GroundHomography(const Eigen::Matrix3d& K, const Rigid3& cam_s_from_cam_t,
                                 const GroundPlane& ground_in_cam_t);

// The same from the two base poses in the odometry frame and the rig.
Eigen::Matrix3d GroundHomographyFromOdometry(const Eigen::Matrix3d& K, const Rigid3& odom_from_base_t,
                                             const Rigid3& odom_from_base_s, const Rigid3& base_from_camera,
                                             const GroundPlane& ground_in_cam);

// cam_s_from_cam_t from base poses and the rig.
Rigid3 RelativeCameraMotion(const Rigid3& odom_from_base_t, const Rigid3& odom_from_base_s,
                            const Rigid3& base_from_camera);

// Applies a homography to a pixel (dehomogenised).
Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& x);

// Epipole in image s of camera t's centre: K dt (dehomogenised); may lie at
// infinity for sideways motion (then a large finite value is returned).
Eigen::Vector2d EpipoleInSource(const Eigen::Matrix3d& K, const Rigid3& cam_s_from_cam_t);

// The paper's rho: a - g = rho (g - e), solved in least squares along g - e.
double ParallaxRho(const Eigen::Vector2d& a, const Eigen::Vector2d& g, const Eigen::Vector2d& e);

}  // namespace org
