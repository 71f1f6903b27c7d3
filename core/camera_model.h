#pragma once

// Camera models of the calibration bundle (formats.md s.3).
//
// Both are a pinhole K = [fx 0 cx; 0 fy cy; 0 0 1] applied after a lens
// distortion of the normalised coordinates (x, y) = (X/Z, Y/Z):
//
// pinhole-radtan (OpenCV's model, distortion [k1 k2 p1 p2 k3]):
//   r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3
//   x_d = x radial + 2 p1 x y + p2 (r2 + 2 x^2)
//   y_d = y radial + p1 (r2 + 2 y^2) + 2 p2 x y
//
// pinhole-equidistant (OpenCV fisheye / Kalibr "equidistant", [k1 k2 k3 k4]):
//   r = |(x, y)|, th = atan(r), th_d = th (1 + k1 th^2 + k2 th^4 + k3 th^6 + k4 th^8)
//   (x_d, y_d) = (th_d / r) (x, y)
//
// Pixels: u = fx x_d + cx, v = fy y_d + cy, origin at the centre of the
// top-left pixel. "Undistorted pixels" are K applied to the undistorted
// normalised coordinates: the image an ideal pinhole with the same K sees.
// Undistortion inverts the distortion by Gauss-Newton (exact to ~1e-12 for
// the distortions real lenses have inside the image).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace org {

enum class CameraModelType { kPinholeRadtan, kPinholeEquidistant };

// "pinhole-radtan" / "pinhole-equidistant".
std::string CameraModelTypeToString(CameraModelType type);
// Throws org::Error listing the accepted names on an unknown one.
CameraModelType CameraModelTypeFromString(const std::string& name);
// Number of distortion coefficients the model takes (radtan: 4 or 5, so 5 here).
int NumDistortionParams(CameraModelType type);

struct CameraModel {
  CameraModelType type = CameraModelType::kPinholeRadtan;
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // radtan: k1 k2 p1 p2 [k3]; equidistant: k1 k2 k3 k4. Empty = no distortion.
  std::vector<double> distortion;

  Eigen::Matrix3d K() const;
  bool HasDistortion() const;

  // Distortion of normalised coordinates and its inverse.
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized) const;
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted_normalized) const;

  // Point in the camera frame (z > 0) -> distorted pixel.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_in_cam) const;
  // Distorted pixel -> ray in the camera frame with z = 1.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  // Distorted pixel <-> undistorted pixel (same K, no distortion).
  Eigen::Vector2d UndistortPixel(const Eigen::Vector2d& pixel) const;
  Eigen::Vector2d DistortPixel(const Eigen::Vector2d& undistorted_pixel) const;

  // The same camera for an image scaled by `factor` (K scales, distortion stays).
  CameraModel Scaled(double factor) const;

  // Returns an empty string when valid, else what is wrong (for error messages).
  std::string Validate() const;
};

}  // namespace org
