#include "calib/floor_tracking.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/ground_homography.h"

namespace org::calib {

bool FloorTrackingOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (max_features < 8) return fail("max_features must be >= 8");
  if (!(min_distance_px > 0)) return fail("min_distance_px must be > 0");
  if (block_size < 3 || block_size % 2 == 0) return fail("block_size must be odd and >= 3");
  if (!(min_texture_snr > 0)) return fail("min_texture_snr must be > 0");
  if (window_px < 5 || window_px % 2 == 0) return fail("window_px must be odd and >= 5");
  if (pyramid_levels < 0 || pyramid_levels > 6) return fail("pyramid_levels must be in [0, 6]");
  if (!(max_forward_backward_px > 0)) return fail("max_forward_backward_px must be > 0");
  if (!(max_range_m > 0)) return fail("max_range_m must be > 0");
  if (border_px < 0 || label_erosion_px < 0) return fail("border_px and label_erosion_px must be >= 0");
  return true;
}

cv::Mat FloorMask(const CameraModel& camera, const GroundPlane& ground, const cv::Mat& labels,
                  const FloorTrackingOptions& options) {
  cv::Mat mask(camera.height, camera.width, CV_8U, cv::Scalar(0));
  if (!labels.empty()) {
    mask.setTo(255, labels == 1);
    if (options.label_erosion_px > 0) {
      const int k = 2 * options.label_erosion_px + 1;
      cv::erode(mask, mask, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    }
  } else {
    for (int v = 0; v < camera.height; ++v) {
      uint8_t* row = mask.ptr<uint8_t>(v);
      for (int u = 0; u < camera.width; ++u) {
        const std::optional<Eigen::Vector3d> p = ground.IntersectRay(camera.Unproject(Eigen::Vector2d(u, v)));
        if (p && p->norm() <= options.max_range_m) row[u] = 255;
      }
    }
  }
  const int b = options.border_px;
  if (b > 0) {
    mask.rowRange(0, std::min(b, mask.rows)).setTo(0);
    mask.rowRange(std::max(0, mask.rows - b), mask.rows).setTo(0);
    mask.colRange(0, std::min(b, mask.cols)).setTo(0);
    mask.colRange(std::max(0, mask.cols - b), mask.cols).setTo(0);
  }
  return mask;
}

double EstimateNoiseSigma(const cv::Mat& gray) {
  // Immerkaer 1996: the kernel [1 -2 1; -2 4 -2; 1 -2 1] cancels planes and
  // has a response of 6 sigma (RMS) on white noise; the median absolute
  // response (0.6745 sigma for a Gaussian) resists edges.
  cv::Mat f;
  gray.convertTo(f, CV_32F);
  const cv::Mat kernel = (cv::Mat_<float>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat r;
  cv::filter2D(f, r, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  r = cv::abs(r);
  std::vector<float> values;
  values.reserve(static_cast<size_t>(r.total()));
  for (int v = 1; v + 1 < r.rows; ++v) {
    const float* row = r.ptr<float>(v);
    values.insert(values.end(), row + 1, row + r.cols - 1);
  }
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2] / (0.6745 * 6.0);
}

cv::Mat UndistortedPixelGrid(const CameraModel& camera) {
  cv::Mat grid(camera.height, camera.width, CV_32FC2);
  for (int v = 0; v < camera.height; ++v) {
    cv::Vec2f* row = grid.ptr<cv::Vec2f>(v);
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector2d p = camera.HasDistortion() ? camera.UndistortPixel(Eigen::Vector2d(u, v)) : Eigen::Vector2d(u, v);
      row[u] = cv::Vec2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
  }
  return grid;
}

WarpedFrame WarpByHomography(const cv::Mat& image_s, const CameraModel& camera, const cv::Mat& undistorted_grid,
                             const Eigen::Matrix3d& h) {
  cv::Mat map(undistorted_grid.size(), CV_32FC2);
  WarpedFrame out;
  out.valid = cv::Mat(undistorted_grid.size(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < map.rows; ++v) {
    const cv::Vec2f* in = undistorted_grid.ptr<cv::Vec2f>(v);
    cv::Vec2f* row = map.ptr<cv::Vec2f>(v);
    uint8_t* ok = out.valid.ptr<uint8_t>(v);
    for (int u = 0; u < map.cols; ++u) {
      const Eigen::Vector3d y = h * Eigen::Vector3d(in[u][0], in[u][1], 1.0);
      if (!(y.z() > 1e-9)) {
        row[u] = cv::Vec2f(-1e6f, -1e6f);
        continue;
      }
      Eigen::Vector2d q = y.hnormalized();
      if (camera.HasDistortion()) q = camera.DistortPixel(q);
      row[u] = cv::Vec2f(static_cast<float>(q.x()), static_cast<float>(q.y()));
      ok[u] = (q.x() >= 0 && q.y() >= 0 && q.x() <= image_s.cols - 1 && q.y() <= image_s.rows - 1) ? 255 : 0;
    }
  }
  cv::remap(image_s, out.image, map, cv::Mat(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

FloorTracks TrackFloor(const cv::Mat& gray_t, const WarpedFrame& warped_s, const cv::Mat& floor_mask_t,
                       const CameraModel& camera, const Eigen::Matrix3d& h_pred, const FloorTrackingOptions& options) {
  FloorTracks out;
  out.noise_sigma = EstimateNoiseSigma(gray_t);

  // Smaller eigenvalue of the structure tensor; on a float image OpenCV
  // scales the Sobel derivatives by 1 / (4 block): a white noise of sigma
  // gives a mean eigenvalue of about 0.75 sigma^2 per axis.
  cv::Mat f, eig;
  gray_t.convertTo(f, CV_32F);
  cv::cornerMinEigenVal(f, eig, options.block_size, 3);
  const double sigma = std::max(out.noise_sigma, 0.5);
  const double threshold = options.min_texture_snr * 0.75 * sigma * sigma;

  // Local maxima above the threshold, strongest first, spaced apart, where
  // the warped frame s is valid.
  cv::Mat dilated;
  cv::dilate(eig, dilated, cv::Mat());
  struct Candidate {
    float score;
    int u, v;
  };
  std::vector<Candidate> candidates;
  for (int v = 0; v < eig.rows; ++v) {
    const float* e = eig.ptr<float>(v);
    const float* d = dilated.ptr<float>(v);
    const uint8_t* m = floor_mask_t.ptr<uint8_t>(v);
    const uint8_t* ok = warped_s.valid.ptr<uint8_t>(v);
    for (int u = 0; u < eig.cols; ++u) {
      if (m[u] && ok[u] && e[u] >= threshold && e[u] >= d[u]) candidates.push_back({e[u], u, v});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  std::vector<cv::Point2f> corners;
  const double min_d2 = options.min_distance_px * options.min_distance_px;
  for (const Candidate& c : candidates) {
    if (static_cast<int>(corners.size()) >= options.max_features) break;
    bool far = true;
    for (const cv::Point2f& p : corners) {
      const double du = p.x - c.u, dv = p.y - c.v;
      if (du * du + dv * dv < min_d2) {
        far = false;
        break;
      }
    }
    if (far) corners.emplace_back(static_cast<float>(c.u), static_cast<float>(c.v));
  }
  out.corners = static_cast<int>(corners.size());
  if (corners.size() < 4) return out;

  // Forward into the warped s, then back.
  cv::Mat warped_gray = warped_s.image;
  if (warped_gray.channels() != 1) cv::cvtColor(warped_s.image, warped_gray, cv::COLOR_BGR2GRAY);
  const cv::Size window(options.window_px, options.window_px);
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<cv::Point2f> forward = corners, back = corners;
  std::vector<uchar> status_f, status_b;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(gray_t, warped_gray, corners, forward, status_f, err, window, options.pyramid_levels, term,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(warped_gray, gray_t, forward, back, status_b, err, window, options.pyramid_levels, term,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  const double margin = options.border_px;
  const double max_fb2 = options.max_forward_backward_px * options.max_forward_backward_px;
  for (size_t i = 0; i < corners.size(); ++i) {
    if (!status_f[i] || !status_b[i]) continue;
    const double dx = back[i].x - corners[i].x, dy = back[i].y - corners[i].y;
    if (dx * dx + dy * dy > max_fb2) continue;
    const cv::Point2f& q = forward[i];
    if (q.x < margin || q.y < margin || q.x > gray_t.cols - 1 - margin || q.y > gray_t.rows - 1 - margin) continue;
    if (!warped_s.valid.at<uint8_t>(cvRound(q.y), cvRound(q.x))) continue;
    const Eigen::Vector2d moved = camera.UndistortPixel(Eigen::Vector2d(q.x, q.y));
    out.raw_t.emplace_back(corners[i].x, corners[i].y);
    out.in_t.push_back(camera.UndistortPixel(Eigen::Vector2d(corners[i].x, corners[i].y)));
    out.in_s.push_back(ApplyHomography(h_pred, moved));
  }
  return out;
}

}  // namespace org::calib
