#pragma once

// Stage 6: ground-pixel parallax of the tracked edge points and its box
// means (the paper's section 3.3-3.4, reference_notes item 5).
//
// With H the ground homography (undistorted pixels of t -> s), x an edge
// point of I_t and a its LK correspondence in I_s (both undistorted):
//   g = H x                       geometric correspondence (x on the floor)
//   err = |a - g|                 homography error (phi)
//   angle = gamma asin((a_y - g_y) / err)   deviation angle (theta; 0 if err = 0)
//   fb = forward-backward error (lambda), in pixels of a reference_width-wide
//        image (fb_working * reference_width / working width)
// gamma = +1 moving forward, -1 backward.
//
// Parallax ratio (the box feature parallax_height): with H_inf = K dR K^-1
// the homography of the plane at infinity (the rotation alone), a_inf =
// H_inf x is where a point infinitely far along x's ray would go, and
// v = g - a_inf is the floor point's own translational image motion. Points
// on the ray of x move along v in proportion to their inverse depth (to
// first order in the motion), so
//   ratio = (a - g) . v / |v|^2 = Z_floor / Z_point - 1 = h / (c - h)
// for a point at height h above the floor and a camera at height c: the
// depth, the baseline, the focal length and the image size cancel. A box's
// ratio is the least-squares one over its tracked points (weights |v|^2,
// each point's ratio clipped to [-0.5, 4]), its height c r / (1 + r)
// (ParallaxHeight): > 0 above the floor, < 0 for a reflection, metres.
//
// A box's geometry is the mean of
// err and angle over the tracked points inside it; its confidence is
// Lambda = 1 / sqrt(mean fb) (points lost by the tracker count as fb =
// lost_fb_error). Boxes with no tracked point inside have no geometry.
// The routing cut tau_gc = 0.1 (reference_notes item 7) is the authors',
// on 1920-wide images; fb is therefore measured in 1920-wide pixels whatever
// the working size, so that the cut means the same thing (at 640 px a
// working-pixel fb of 33 px already gives Lambda = 0.1).
//
// Why the sign works: moving forward, a point above the floor is nearer than
// the floor point it covers, so it moves faster in the image: seen from the
// earlier frame it lies closer to the epipole (rho < 0), and below the
// horizon (y grows away from the epipole) that is upwards: a_y < g_y, angle
// < 0. A reflection (below the floor) gives angle > 0.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/ground_plane.h"
#include "detect/point_tracker.h"
#include "detect/row_buckets.h"

namespace org::detect {

struct PointParallax {
  cv::Point2f x;          // working pixels in I_t (distorted, as tracked)
  float error = 0;        // |a - g|, px
  float angle = 0;        // radians in [-pi/2, pi/2]
  float fb_error = 0;     // reference px (see above), lost_fb_error for lost points
  bool tracked = false;   // LK succeeded both ways
  float ratio = 0;        // (a - g) . v / |v|^2, clipped to [kMinParallaxRatio, kMaxParallaxRatio]
  float ratio_weight = 0; // |v|^2 (px^2); 0 when untracked or v = 0
};

inline constexpr float kMinParallaxRatio = -0.5f;  // h = -c: a reflection as deep as the camera is high
inline constexpr float kMaxParallaxRatio = 4.0f;   // h = 0.8 c

struct ParallaxOptions {
  float reference_width = 1920.f;  // fb errors are measured in pixels of an image this wide
  float lost_fb_error = 300.f;     // fb error of lost points, and its cap (reference px):
                                   // a box of lost points gets Lambda = 0.058 < tau_gc
  // A track whose residual across its epipolar line, |(a - g) x v| / |v|,
  // exceeds this (working px) is taken as lost: the parallax of any point on
  // x's ray runs along v, so such a track followed something else. Needs the
  // rotation (H_inf); checked where |v| >= 1 px. 0 = off.
  float max_epipolar_residual = 0.f;
  bool Check(std::string* why) const;
};

// Where each edge point x of frame t would be in frame s if it lay on the
// floor: g = H x (undistorted through `camera`, distorted back), for the
// tracker to start from (TrackerOptions::start_at_floor_prediction). A point
// whose ray does not meet the floor (at or above the horizon), or whose g
// falls more than a quarter of the image outside it, starts at x itself.
std::vector<cv::Point2f> FloorPredictions(const std::vector<cv::Point2f>& points, const CameraModel& camera,
                                          const Eigen::Matrix3d& H, const GroundPlane& ground, cv::Size size);

// Per-point parallax. `camera` is the camera at the working resolution (its
// undistortion is applied to x and a); H maps undistorted working pixels of
// t to s; gamma is +1 / -1; H_inf is the rotation's homography K dR K^-1 of
// the same pixels (the identity where the rotation is unknown, as with an
// external homography: then v is the floor's whole image motion g - x).
std::vector<PointParallax> ComputeParallax(const std::vector<TrackedPoint>& tracks,
                                           const CameraModel& camera, const Eigen::Matrix3d& H,
                                           int gamma, const Eigen::Matrix3d& H_inf,
                                           const ParallaxOptions& options = {});

// The height above the floor (m) of a parallax ratio r for a camera c metres
// above it: c r / (1 + r), r clipped as the points' ratios.
float ParallaxHeight(float ratio, double camera_height);

struct BoxGeometry {
  int num_points = 0;          // edge points inside (tracked or not)
  int num_tracked = 0;         // of which tracked
  float homography_error = 0;  // mean over tracked points
  float deviation_angle = 0;   // mean over tracked points
  float parallax_ratio = 0;    // least squares over tracked points (weights |v|^2); 0 without weight
  float mean_fb_error = 0;     // over all points inside
  float confidence = 0;        // 1 / sqrt(mean fb); +inf-safe: capped at 1e6
  bool valid() const { return num_tracked > 0; }
};

// Box means from per-point values. The points (at their rounded pixels) are
// grouped by row and sorted by column (RowBuckets), so a box costs one
// binary search per row plus the points inside: a few thousand points need
// no dense per-value integral images (which cost 18 MB of fresh pages per
// frame at 640 x 360).
class BoxGeometryIndex {
 public:
  BoxGeometryIndex(const std::vector<PointParallax>& points, cv::Size image_size);
  BoxGeometry Of(const cv::Rect& box) const;

 private:
  struct Point {
    float error, angle, fb_error, ratio, ratio_weight;
    bool tracked;
  };
  cv::Size size_;
  RowBuckets<Point> points_;
};

}  // namespace org::detect
