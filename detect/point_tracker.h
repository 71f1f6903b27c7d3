#pragma once

// Stage 5: forward-backward pyramidal Lucas-Kanade tracking of the edge
// points (reference_notes item 4). Each point x of I_t is tracked into I_s
// (a = fwd(x)), then back into I_t (x' = bwd(a)); the forward-backward error
// is |x - x'| (Kalal et al. 2010). Points whose tracking fails either way are
// flagged and get fb_error = +inf.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org::detect {

struct TrackerOptions {
  // Speed: the cost is points x window^2 x iterations, twice (forward and
  // backward), linear in the points. Measured at 640 x 360 (BM_Tracking in
  // bench/detect_stages_bench.cc): 3000 points take half the time of 6000
  // and each point's track is the same (it depends only on its own window);
  // a 15 px (17 px) window moves 20 % (14 %) of the correspondences by more
  // than 1 px and 10 iterations 6 %, so window and iterations stay at
  // OpenCV's defaults and only the number of points is capped.
  int window = 21;         // LK window side (OpenCV default 21x21)
  int max_level = 3;       // pyramid levels above the base (OpenCV default 3)
  int max_iterations = 30; // per level (OpenCV default)
  double epsilon = 0.01;   // (OpenCV default)
  int max_points = 3000;   // subsample evenly to at most this many points (0 = all)
  // Start each point's forward search at the floor homography's prediction
  // g = H x (the detector passes it for points whose ray meets the floor)
  // instead of at x. LK then only has to find the parallax a - g, not the
  // whole floor motion: a low camera sees the near floor move tens of px per
  // pair, beyond what the pyramid recovers, and a point caught halfway is
  // lost or, worse, reads as parallax. Models record it (old ones: off).
  bool start_at_floor_prediction = true;
  // Second chance: a point tracked from a given start (start_s) that is lost
  // or comes back more than this many px off (fb error, in the tracking
  // images' pixels) is tracked again from x, and the track with the smaller
  // fb error is kept. The floor prediction is the wrong start for a point on
  // an obstacle close to a low camera (its parallax, the signal, can be tens
  // of px). 0 = off; models record it (old ones: off).
  float retry_from_x_fb_px = 0.f;
  bool Check(std::string* why) const;
};

struct TrackedPoint {
  cv::Point2f x;         // in I_t (working pixels)
  cv::Point2f a;         // appearance correspondence in I_s
  float fb_error = 0;    // |x - bwd(fwd(x))|, px; +inf when lost
  bool ok = false;
};

// Prebuilt pyramid of one grey frame, reusable as either side of a pair.
struct TrackingImage {
  std::vector<cv::Mat> pyramid;
  cv::Size size;
};
TrackingImage BuildTrackingImage(const cv::Mat& gray, const TrackerOptions& options);

// `start_s` (optional, one per point, in I_s's pixels): where the forward
// search of each point starts (cv::OPTFLOW_USE_INITIAL_FLOW); without it,
// at the point itself (and with it, again at the point itself for the
// points that retry_from_x_fb_px gives a second chance). The way back
// always starts at x.
std::vector<TrackedPoint> TrackPoints(const TrackingImage& image_t, const TrackingImage& image_s,
                                      const std::vector<cv::Point2f>& points_t,
                                      const TrackerOptions& options,
                                      const std::vector<cv::Point2f>* start_s = nullptr);

// TrackPoints for points given in the pixels of an image of `points_size`
// while the tracking images have another size (tracking at a finer
// resolution than the proposals: at 640 px and a 5 cm baseline a 2 cm
// obstacle's parallax is ~0.2 px, below LK's noise). With the scales
// s_x = W_track / W_points, s_y = H_track / H_points (pixel centres kept,
// as cv::resize does):
//   u_track + 0.5 = s_x (u + 0.5),  v_track + 0.5 = s_y (v + 0.5)
// each point is tracked at the tracking size and its correspondence a is
// mapped back the same way; fb_error is divided by sqrt(s_x s_y). So x, a
// and fb_error are in the points' pixels (`start_s` too). Equal sizes:
// TrackPoints itself.
std::vector<TrackedPoint> TrackPointsAtScale(const TrackingImage& image_t, const TrackingImage& image_s,
                                             const std::vector<cv::Point2f>& points_t, cv::Size points_size,
                                             const TrackerOptions& options,
                                             const std::vector<cv::Point2f>* start_s = nullptr);

// Evenly spaced subset of indices 0..n-1 of at most max_points (all when 0).
std::vector<size_t> SubsampleIndices(size_t n, int max_points);

}  // namespace org::detect
