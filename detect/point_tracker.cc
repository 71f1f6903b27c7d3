#include "detect/point_tracker.h"

#include <cmath>
#include <limits>

#include <opencv2/video/tracking.hpp>

#include "core/error.h"

namespace org::detect {

bool TrackerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (window < 3 || window % 2 == 0) return fail("tracker.window must be odd and >= 3");
  if (max_level < 0 || max_level > 8) return fail("tracker.max_level must be in 0..8");
  if (max_iterations < 1) return fail("tracker.max_iterations must be >= 1");
  if (!(epsilon > 0)) return fail("tracker.epsilon must be > 0");
  if (max_points < 0) return fail("tracker.max_points must be >= 0 (0 = all)");
  return true;
}

TrackingImage BuildTrackingImage(const cv::Mat& gray, const TrackerOptions& options) {
  ORG_CHECK(gray.type() == CV_8U) << "tracking needs an 8-bit grey image";
  TrackingImage image;
  image.size = gray.size();
  cv::buildOpticalFlowPyramid(gray, image.pyramid, cv::Size(options.window, options.window),
                              options.max_level, true);
  return image;
}

std::vector<size_t> SubsampleIndices(size_t n, int max_points) {
  std::vector<size_t> out;
  if (max_points <= 0 || n <= static_cast<size_t>(max_points)) {
    out.resize(n);
    for (size_t i = 0; i < n; ++i) out[i] = i;
    return out;
  }
  out.reserve(max_points);
  const double step = static_cast<double>(n) / max_points;
  for (int k = 0; k < max_points; ++k) out.push_back(static_cast<size_t>(k * step));
  return out;
}

std::vector<TrackedPoint> TrackPoints(const TrackingImage& image_t, const TrackingImage& image_s,
                                      const std::vector<cv::Point2f>& points_t,
                                      const TrackerOptions& options) {
  std::vector<TrackedPoint> out(points_t.size());
  if (points_t.empty()) return out;
  ORG_CHECK(image_t.size == image_s.size) << "tracked frames differ in size";
  const cv::Size win(options.window, options.window);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
                                  options.epsilon);
  std::vector<cv::Point2f> forward, backward;
  std::vector<uchar> status_f, status_b;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(image_t.pyramid, image_s.pyramid, points_t, forward, status_f, err, win,
                           options.max_level, criteria);
  backward = points_t;  // initial guess for the way back
  cv::calcOpticalFlowPyrLK(image_s.pyramid, image_t.pyramid, forward, backward, status_b, err, win,
                           options.max_level, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  for (size_t i = 0; i < points_t.size(); ++i) {
    TrackedPoint& p = out[i];
    p.x = points_t[i];
    p.a = forward[i];
    p.ok = status_f[i] && status_b[i] && std::isfinite(forward[i].x) && std::isfinite(backward[i].x);
    p.fb_error = p.ok ? static_cast<float>(cv::norm(points_t[i] - backward[i]))
                      : std::numeric_limits<float>::infinity();
  }
  return out;
}

}  // namespace org::detect
