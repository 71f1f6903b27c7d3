#include "core/camera_model.h"

#include <cmath>

#include <Eigen/Dense>

#include "core/error.h"

namespace org {

std::string CameraModelTypeToString(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinholeRadtan: return "pinhole-radtan";
    case CameraModelType::kPinholeEquidistant: return "pinhole-equidistant";
  }
  return "unknown";
}

CameraModelType CameraModelTypeFromString(const std::string& name) {
  if (name == "pinhole-radtan") return CameraModelType::kPinholeRadtan;
  if (name == "pinhole-equidistant") return CameraModelType::kPinholeEquidistant;
  throw Error("unknown camera model '" + name + "' (expected pinhole-radtan or pinhole-equidistant)");
}

int NumDistortionParams(CameraModelType type) {
  return type == CameraModelType::kPinholeRadtan ? 5 : 4;
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool CameraModel::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

namespace {

double Coef(const std::vector<double>& d, size_t i) { return i < d.size() ? d[i] : 0.0; }

// Distortion and its 2x2 Jacobian with respect to the normalised point.
Eigen::Vector2d DistortWithJacobian(const CameraModel& cam, const Eigen::Vector2d& p, Eigen::Matrix2d* jac) {
  const auto& d = cam.distortion;
  const double x = p.x(), y = p.y();
  if (cam.type == CameraModelType::kPinholeRadtan) {
    const double k1 = Coef(d, 0), k2 = Coef(d, 1), p1 = Coef(d, 2), p2 = Coef(d, 3), k3 = Coef(d, 4);
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // d radial / d r2
    Eigen::Vector2d out(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                        y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
    if (jac) {
      (*jac)(0, 0) = radial + x * dradial * 2 * x + 2 * p1 * y + p2 * 6 * x;
      (*jac)(0, 1) = x * dradial * 2 * y + 2 * p1 * x + p2 * 2 * y;
      (*jac)(1, 0) = y * dradial * 2 * x + p1 * 2 * x + 2 * p2 * y;
      (*jac)(1, 1) = radial + y * dradial * 2 * y + p1 * 6 * y + 2 * p2 * x;
    }
    return out;
  }
  // Equidistant.
  const double k1 = Coef(d, 0), k2 = Coef(d, 1), k3 = Coef(d, 2), k4 = Coef(d, 3);
  const double r = std::sqrt(x * x + y * y);
  if (r < 1e-12) {
    if (jac) jac->setIdentity();
    return p;
  }
  const double th = std::atan(r);
  const double th2 = th * th;
  const double poly = 1 + th2 * (k1 + th2 * (k2 + th2 * (k3 + th2 * k4)));
  const double thd = th * poly;
  const double scale = thd / r;
  if (jac) {
    const double dthd_dth = 1 + th2 * (3 * k1 + th2 * (5 * k2 + th2 * (7 * k3 + th2 * 9 * k4)));
    const double dth_dr = 1.0 / (1 + r * r);
    const double dscale_dr = (dthd_dth * dth_dr * r - thd) / (r * r);
    (*jac)(0, 0) = scale + x * dscale_dr * x / r;
    (*jac)(0, 1) = x * dscale_dr * y / r;
    (*jac)(1, 0) = y * dscale_dr * x / r;
    (*jac)(1, 1) = scale + y * dscale_dr * y / r;
  }
  return scale * p;
}

}  // namespace

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& normalized) const {
  if (distortion.empty()) return normalized;
  return DistortWithJacobian(*this, normalized, nullptr);
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& distorted) const {
  if (!HasDistortion()) return distorted;
  // Gauss-Newton on Distort(p) = distorted, starting at the distorted point.
  Eigen::Vector2d p = distorted;
  for (int iter = 0; iter < 30; ++iter) {
    Eigen::Matrix2d jac;
    const Eigen::Vector2d residual = DistortWithJacobian(*this, p, &jac) - distorted;
    if (residual.squaredNorm() < 1e-28) break;
    const Eigen::Vector2d step = jac.partialPivLu().solve(residual);
    p -= step;
    if (step.squaredNorm() < 1e-30) break;
  }
  return p;
}

Eigen::Vector2d CameraModel::Project(const Eigen::Vector3d& p_in_cam) const {
  const Eigen::Vector2d n(p_in_cam.x() / p_in_cam.z(), p_in_cam.y() / p_in_cam.z());
  const Eigen::Vector2d d = Distort(n);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector3d CameraModel::Unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  const Eigen::Vector2d n = Undistort(d);
  return {n.x(), n.y(), 1.0};
}

Eigen::Vector2d CameraModel::UndistortPixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d ray = Unproject(pixel);
  return {fx * ray.x() + cx, fy * ray.y() + cy};
}

Eigen::Vector2d CameraModel::DistortPixel(const Eigen::Vector2d& undistorted_pixel) const {
  return Project(Eigen::Vector3d((undistorted_pixel.x() - cx) / fx, (undistorted_pixel.y() - cy) / fy, 1.0));
}

CameraModel CameraModel::Scaled(double factor) const {
  CameraModel out = *this;
  out.width = static_cast<int>(std::lround(width * factor));
  out.height = static_cast<int>(std::lround(height * factor));
  out.fx *= factor;
  out.fy *= factor;
  // Pixel centres: u' + 0.5 = factor (u + 0.5).
  out.cx = factor * (cx + 0.5) - 0.5;
  out.cy = factor * (cy + 0.5) - 0.5;
  return out;
}

std::string CameraModel::Validate() const {
  if (width <= 0 || height <= 0) return "width and height must be positive";
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) return "fx and fy must be positive";
  if (!std::isfinite(cx) || !std::isfinite(cy)) return "cx and cy must be finite";
  for (double d : distortion) {
    if (!std::isfinite(d)) return "distortion coefficients must be finite";
  }
  if (type == CameraModelType::kPinholeRadtan && !distortion.empty() && distortion.size() != 4 &&
      distortion.size() != 5) {
    return "pinhole-radtan takes 4 or 5 distortion coefficients [k1, k2, p1, p2, (k3)], got " +
           std::to_string(distortion.size());
  }
  if (type == CameraModelType::kPinholeEquidistant && !distortion.empty() && distortion.size() != 4) {
    return "pinhole-equidistant takes 4 distortion coefficients [k1, k2, k3, k4], got " +
           std::to_string(distortion.size());
  }
  return "";
}

}  // namespace org
