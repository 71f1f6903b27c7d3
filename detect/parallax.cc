#include "detect/parallax.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/ground_homography.h"

namespace org::detect {

bool ParallaxOptions::Check(std::string* why) const {
  if (!(lost_fb_error > 0)) {
    if (why) *why = "parallax.lost_fb_error must be > 0 (px)";
    return false;
  }
  if (!(reference_width > 0)) {
    if (why) *why = "parallax.reference_width must be > 0 (px)";
    return false;
  }
  if (!(max_epipolar_residual >= 0)) {
    if (why) *why = "parallax.max_epipolar_residual must be >= 0 (px; 0 = off)";
    return false;
  }
  return true;
}

std::vector<cv::Point2f> FloorPredictions(const std::vector<cv::Point2f>& points, const CameraModel& camera,
                                          const Eigen::Matrix3d& H, const GroundPlane& ground, cv::Size size) {
  const Eigen::Matrix3d K_inv = camera.K().inverse();
  const double margin_x = 0.25 * size.width, margin_y = 0.25 * size.height;
  std::vector<cv::Point2f> out;
  out.reserve(points.size());
  for (const cv::Point2f& p : points) {
    const Eigen::Vector2d u = camera.UndistortPixel(Eigen::Vector2d(p.x, p.y));
    const Eigen::Vector3d ray = K_inv * u.homogeneous();
    cv::Point2f start = p;
    if (ground.normal.dot(ray) < 0) {
      const Eigen::Vector3d h = H * u.homogeneous();
      if (h.z() > 0) {
        const Eigen::Vector2d g = camera.DistortPixel(h.hnormalized());
        if (g.x() > -margin_x && g.x() < size.width + margin_x && g.y() > -margin_y && g.y() < size.height + margin_y) {
          start = cv::Point2f(static_cast<float>(g.x()), static_cast<float>(g.y()));
        }
      }
    }
    out.push_back(start);
  }
  return out;
}

std::vector<PointParallax> ComputeParallax(const std::vector<TrackedPoint>& tracks,
                                           const CameraModel& camera, const Eigen::Matrix3d& H,
                                           int gamma, const Eigen::Matrix3d& H_inf,
                                           const ParallaxOptions& options) {
  ORG_CHECK(gamma == 1 || gamma == -1) << "gamma = " << gamma;
  ORG_CHECK(camera.width > 0) << "the working camera has no width";
  const bool distorted = camera.HasDistortion();
  const float to_reference = options.reference_width / static_cast<float>(camera.width);
  std::vector<PointParallax> out(tracks.size());
  for (size_t i = 0; i < tracks.size(); ++i) {
    const TrackedPoint& t = tracks[i];
    PointParallax& p = out[i];
    p.x = t.x;
    p.tracked = t.ok;
    p.fb_error = t.ok ? std::min(t.fb_error * to_reference, options.lost_fb_error) : options.lost_fb_error;
    if (!t.ok) continue;
    Eigen::Vector2d x(t.x.x, t.x.y), a(t.a.x, t.a.y);
    if (distorted) {
      x = camera.UndistortPixel(x);
      a = camera.UndistortPixel(a);
    }
    const Eigen::Vector2d g = ApplyHomography(H, x);
    const Eigen::Vector2d d = a - g;
    const double err = d.norm();
    p.error = static_cast<float>(err);
    p.angle = err > 0 ? static_cast<float>(gamma * std::asin(std::clamp(d.y() / err, -1.0, 1.0))) : 0.f;
    if (!std::isfinite(p.error)) {  // H sent the point to infinity (above the horizon)
      p.tracked = false;
      p.error = 0;
      p.angle = 0;
      continue;
    }
    const Eigen::Vector2d v = g - ApplyHomography(H_inf, x);
    const double w = v.squaredNorm();
    if (options.max_epipolar_residual > 0 && w >= 1.0 && std::isfinite(w) &&
        std::abs(d.x() * v.y() - d.y() * v.x()) > options.max_epipolar_residual * std::sqrt(w)) {
      p = PointParallax{};
      p.x = t.x;
      p.fb_error = options.lost_fb_error;
      continue;
    }
    if (w > 1e-12 && std::isfinite(w)) {
      p.ratio = static_cast<float>(std::clamp(d.dot(v) / w, double{kMinParallaxRatio}, double{kMaxParallaxRatio}));
      p.ratio_weight = static_cast<float>(w);
    }
  }
  return out;
}

float ParallaxHeight(float ratio, double camera_height) {
  const double r = std::clamp(double{ratio}, double{kMinParallaxRatio}, double{kMaxParallaxRatio});
  return static_cast<float>(camera_height * r / (1.0 + r));
}

BoxGeometryIndex::BoxGeometryIndex(const std::vector<PointParallax>& points, cv::Size image_size)
    : size_(image_size), points_(image_size.height) {
  for (const PointParallax& p : points) {
    const int c = static_cast<int>(std::lround(p.x.x)), r = static_cast<int>(std::lround(p.x.y));
    if (c < 0 || r < 0 || c >= image_size.width || r >= image_size.height) continue;
    points_.Add(r, c, Point{p.error, p.angle, p.fb_error, p.ratio, p.ratio_weight, p.tracked});
  }
  points_.Finish();
}

BoxGeometry BoxGeometryIndex::Of(const cv::Rect& box_in) const {
  BoxGeometry g;
  const cv::Rect r = box_in & cv::Rect(0, 0, size_.width, size_.height);
  if (r.area() <= 0) return g;
  double error = 0, angle = 0, fb = 0, ratio = 0, weight = 0;
  points_.ForEachIn(r, [&](int, int, const Point& p) {
    ++g.num_points;
    fb += p.fb_error;
    if (!p.tracked) return;
    ++g.num_tracked;
    error += p.error;
    angle += p.angle;
    ratio += double{p.ratio_weight} * p.ratio;
    weight += p.ratio_weight;
  });
  if (weight > 0) g.parallax_ratio = static_cast<float>(ratio / weight);
  if (g.num_points > 0) {
    g.mean_fb_error = static_cast<float>(fb / g.num_points);
    g.confidence = g.mean_fb_error > 1e-12f ? 1.f / std::sqrt(g.mean_fb_error) : 1e6f;
  }
  if (g.num_tracked > 0) {
    g.homography_error = static_cast<float>(error / g.num_tracked);
    g.deviation_angle = static_cast<float>(angle / g.num_tracked);
  }
  return g;
}

}  // namespace org::detect
