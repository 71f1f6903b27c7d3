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
  if (!(retry_from_x_fb_px >= 0.f)) return fail("tracker.retry_from_x_fb_px must be >= 0 (0 = off)");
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

// TrackerOptions::retry_from_x_fb_px: the points lost or above it, tracked
// again from x; the smaller fb error wins.
static void RetryFromThePoints(const TrackingImage& image_t, const TrackingImage& image_s,
                               const TrackerOptions& options, std::vector<TrackedPoint>* tracks) {
  std::vector<size_t> retry;
  std::vector<cv::Point2f> points;
  for (size_t i = 0; i < tracks->size(); ++i) {
    const TrackedPoint& p = (*tracks)[i];
    if (!p.ok || !(p.fb_error <= options.retry_from_x_fb_px)) {
      retry.push_back(i);
      points.push_back(p.x);
    }
  }
  if (retry.empty()) return;
  const std::vector<TrackedPoint> again = TrackPoints(image_t, image_s, points, options, nullptr);
  for (size_t k = 0; k < retry.size(); ++k) {
    TrackedPoint& p = (*tracks)[retry[k]];
    if (again[k].ok && !(p.ok && p.fb_error <= again[k].fb_error)) p = again[k];
  }
}

std::vector<TrackedPoint> TrackPoints(const TrackingImage& image_t, const TrackingImage& image_s,
                                      const std::vector<cv::Point2f>& points_t,
                                      const TrackerOptions& options,
                                      const std::vector<cv::Point2f>* start_s) {
  std::vector<TrackedPoint> out(points_t.size());
  if (points_t.empty()) return out;
  ORG_CHECK(image_t.size == image_s.size) << "tracked frames differ in size";
  ORG_CHECK(start_s == nullptr || start_s->size() == points_t.size()) << "tracking: one start per point";
  const cv::Size win(options.window, options.window);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
                                  options.epsilon);
  std::vector<cv::Point2f> forward;
  std::vector<uchar> status_f, status_b;
  std::vector<float> err;
  if (start_s != nullptr) forward = *start_s;
  cv::calcOpticalFlowPyrLK(image_t.pyramid, image_s.pyramid, points_t, forward, status_f, err, win,
                           options.max_level, criteria, start_s != nullptr ? cv::OPTFLOW_USE_INITIAL_FLOW : 0);
  // The way back only for the points found forward (each point's track
  // depends on its own window alone), starting from where they came from.
  std::vector<size_t> found;
  std::vector<cv::Point2f> from, back;
  for (size_t i = 0; i < points_t.size(); ++i) {
    if (!status_f[i] || !std::isfinite(forward[i].x)) continue;
    found.push_back(i);
    from.push_back(forward[i]);
    back.push_back(points_t[i]);  // initial guess
  }
  if (!found.empty()) {
    cv::calcOpticalFlowPyrLK(image_s.pyramid, image_t.pyramid, from, back, status_b, err, win, options.max_level,
                             criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  }
  for (size_t i = 0; i < points_t.size(); ++i) {
    out[i].x = points_t[i];
    out[i].a = forward[i];
    out[i].ok = false;
    out[i].fb_error = std::numeric_limits<float>::infinity();
  }
  for (size_t k = 0; k < found.size(); ++k) {
    TrackedPoint& p = out[found[k]];
    p.ok = status_b[k] && std::isfinite(back[k].x);
    if (p.ok) p.fb_error = static_cast<float>(cv::norm(p.x - back[k]));
  }
  if (start_s != nullptr && options.retry_from_x_fb_px > 0.f) RetryFromThePoints(image_t, image_s, options, &out);
  return out;
}

std::vector<TrackedPoint> TrackPointsAtScale(const TrackingImage& image_t, const TrackingImage& image_s,
                                             const std::vector<cv::Point2f>& points_t, cv::Size points_size,
                                             const TrackerOptions& options,
                                             const std::vector<cv::Point2f>* start_s) {
  if (image_t.size == points_size) return TrackPoints(image_t, image_s, points_t, options, start_s);
  ORG_CHECK(points_size.width > 0 && points_size.height > 0) << "tracking: the points' image size is empty";
  const float sx = static_cast<float>(image_t.size.width) / points_size.width;
  const float sy = static_cast<float>(image_t.size.height) / points_size.height;
  const float fb_scale = 1.f / std::sqrt(sx * sy);
  const auto up = [&](const std::vector<cv::Point2f>& in) {
    std::vector<cv::Point2f> scaled;
    scaled.reserve(in.size());
    for (const cv::Point2f& p : in) scaled.emplace_back(sx * (p.x + 0.5f) - 0.5f, sy * (p.y + 0.5f) - 0.5f);
    return scaled;
  };
  const std::vector<cv::Point2f> scaled_start = start_s ? up(*start_s) : std::vector<cv::Point2f>();
  std::vector<TrackedPoint> tracks = TrackPoints(image_t, image_s, up(points_t), options, start_s ? &scaled_start : nullptr);
  for (size_t i = 0; i < tracks.size(); ++i) {
    TrackedPoint& p = tracks[i];
    p.x = points_t[i];
    p.a = cv::Point2f((p.a.x + 0.5f) / sx - 0.5f, (p.a.y + 0.5f) / sy - 0.5f);
    if (p.ok) p.fb_error *= fb_scale;
  }
  return tracks;
}

}  // namespace org::detect
