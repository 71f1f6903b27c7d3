#pragma once

// Stage 6b: box proposals from the tracked edge points that stand above the
// floor, for obstacles that the edge boxes miss.
//
// EdgeBoxes scores a box by the edge groups wholly inside it, and groups
// chained to the outside at high affinity count for nothing. A large
// obstacle near the camera whose outline runs on into a floor line, a
// shadow or its own reflection therefore gets no box of its own among the
// thousands proposed (issue 15 note: on the main test split 14 of the 34
// obstacles over 4000 px, with a best proposal of pixel IoU ~0.2), though its
// edges are tracked and their parallax says plainly that they stand above
// the floor. The parallax does not care how the edges are chained:
//
//   - a point with parallax ratio r (parallax.h) lies c r / (1 + r) above
//     the floor for a camera c above it; it is taken as standing above the
//     floor when that height reaches min_height (and stays below
//     max_height: walls and table tops are no obstacles), its parallax
//     along the epipolar line, r |v|, reaches min_parallax_px (a floor
//     point's r is LK's noise over |v|, large near the epipole), and it was
//     tracked with a forward-backward error of at most max_fb_error;
//   - the point's position in the camera frame follows from the same ratio:
//     the floor point g' that x's ray meets lies at depth t_f along the ray,
//     the point itself at t_f / (1 + r);
//   - such points nearer each other than link_distance in the image (a
//     share of the image width, one clustering per value) and than
//     max_relative_gap times the nearer one's range in space form clusters:
//     single linkage (union-find over a grid of cells of that size). The
//     space rule keeps an obstacle apart from the furniture behind it that
//     its outline touches in the image;
//   - each cluster of at least min_points gives the bounding box of its
//     points, grown by margin_px, and that box with its bottom moved down to
//     each of foot_quantiles of the rows of the points' feet (each point's
//     position P dropped onto the floor, P - height n, projected): the
//     points near the floor contact have heights below min_height, so the
//     cluster's lowest point lies above the obstacle's bottom, and the feet
//     of its top edge are where it meets the floor;
//   - boxes outside the proposals' size limits (WithinSizeLimits) or larger
//     than max_area_share of the image are dropped, and a box with box IoU
//     >= max_iou with an earlier one is not repeated.
// Reflections (below the floor, r < 0) never form such clusters; walls and
// furniture do, and the forests score them as any other box.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/ground_plane.h"
#include "detect/box_proposals.h"
#include "detect/parallax.h"

namespace org::detect {

struct GeometryProposalOptions {
  bool enabled = false;
  float min_height = 0.01f;        // m above the floor
  // Higher points are not an obstacle's (walls, furniture): at most
  // max_height m and max_height_share of the camera's height (a ratio
  // clipped at kMaxParallaxRatio reads 0.8 of it, whatever the point).
  float max_height = 0.4f;
  float max_height_share = 0.7f;
  float min_parallax_px = 0.75f;   // working px along the epipolar line
  float max_fb_error = 6.f;        // reference px (PointParallax::fb_error)
  std::vector<float> link_distances = {0.015f, 0.04f};  // shares of the image width
  int min_points = 4;
  float max_relative_gap = 0.15f;  // of the nearer point's range
  float margin_px = 1.f;
  std::vector<float> foot_quantiles = {0.75f, 0.9f, 1.f};
  float max_area_share = 0.25f;
  float max_iou = 0.9f;
  bool Check(std::string* why) const;
};

// Whether a tracked point stands above the floor (the first rule above).
bool StandsAboveFloor(const PointParallax& p, double camera_height, const GeometryProposalOptions& options);

// The point's position in the camera frame (m), from its parallax ratio;
// nullopt when x's ray does not meet the floor.
std::optional<Eigen::Vector3d> PositionOf(const PointParallax& p, const CameraModel& camera, const GroundPlane& ground);

// Where the point's position dropped onto the floor appears (distorted
// working px); nullopt without a position or behind the camera.
std::optional<cv::Point2f> FootOf(const PointParallax& p, const CameraModel& camera, const GroundPlane& ground);

// The points standing above the floor that have a position: indices into
// the points and their positions (camera frame, m). `camera`: the working
// camera (distorted pixels, as the points), `ground` the floor in its frame.
struct RaisedPoints {
  std::vector<int> index;
  std::vector<Eigen::Vector3d> position;
};
RaisedPoints FindRaisedPoints(const std::vector<PointParallax>& points, const CameraModel& camera,
                              const GroundPlane& ground, const GeometryProposalOptions& options);

// Clusters of the raised points: indices into `points`, for one link
// distance (working px).
std::vector<std::vector<int>> ClusterRaisedPoints(const std::vector<PointParallax>& points, const RaisedPoints& raised,
                                                  float link_distance_px, const GeometryProposalOptions& options);
// The same, finding the raised points first.
std::vector<std::vector<int>> ClusterRaisedPoints(const std::vector<PointParallax>& points,
                                                  const CameraModel& camera, const GroundPlane& ground,
                                                  float link_distance_px, const GeometryProposalOptions& options);

// The boxes of the rules above (working px), in the order found: link
// distances in turn, clusters by decreasing size, then the extensions.
// `proposal_options` gives the size limits.
std::vector<cv::Rect2f> ProposeFromGeometry(const std::vector<PointParallax>& points, const CameraModel& camera,
                                            const GroundPlane& ground, cv::Size image_size, const GeometryProposalOptions& options,
                                            const ProposalOptions& proposal_options);

}  // namespace org::detect
