#include "detect/geometry_proposals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "core/quantile.h"
#include "detect/probability_map.h"

namespace org::detect {

bool GeometryProposalOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (!(min_height >= 0)) out << "geometry_proposals.min_height must be >= 0 m, got " << min_height << "; ";
  if (!(max_height > min_height)) {
    out << "geometry_proposals.max_height must be above min_height (" << min_height << " m), got " << max_height << "; ";
  }
  if (!(max_height_share > 0 && max_height_share <= 1)) {
    out << "geometry_proposals.max_height_share must be in (0, 1], got " << max_height_share << "; ";
  }
  if (!(min_parallax_px >= 0)) out << "geometry_proposals.min_parallax_px must be >= 0, got " << min_parallax_px << "; ";
  if (!(max_fb_error > 0)) out << "geometry_proposals.max_fb_error must be > 0, got " << max_fb_error << "; ";
  if (link_distances.empty()) out << "geometry_proposals.link_distances must not be empty; ";
  for (float d : link_distances) {
    if (!(d > 0 && d < 1)) out << "geometry_proposals.link_distances must be in (0, 1), got " << d << "; ";
  }
  if (min_points < 2) out << "geometry_proposals.min_points must be >= 2, got " << min_points << "; ";
  if (!(max_relative_gap > 0)) out << "geometry_proposals.max_relative_gap must be > 0, got " << max_relative_gap << "; ";
  if (!(margin_px >= 0)) out << "geometry_proposals.margin_px must be >= 0, got " << margin_px << "; ";
  for (float q : foot_quantiles) {
    if (!(q >= 0 && q <= 1)) out << "geometry_proposals.foot_quantiles must be in [0, 1], got " << q << "; ";
  }
  if (!(max_area_share > 0 && max_area_share <= 1)) {
    out << "geometry_proposals.max_area_share must be in (0, 1], got " << max_area_share << "; ";
  }
  if (!(max_iou > 0 && max_iou <= 1)) out << "geometry_proposals.max_iou must be in (0, 1], got " << max_iou << "; ";
  if (why) *why = out.str();
  return out.str().empty();
}

bool StandsAboveFloor(const PointParallax& p, double camera_height, const GeometryProposalOptions& options) {
  if (!p.tracked || p.ratio_weight <= 0 || p.fb_error > options.max_fb_error) return false;
  if (p.ratio * std::sqrt(p.ratio_weight) < options.min_parallax_px) return false;
  const float height = ParallaxHeight(p.ratio, camera_height);
  const float max_height = std::min(options.max_height, static_cast<float>(options.max_height_share * camera_height));
  return height >= options.min_height && height <= max_height;
}

std::optional<Eigen::Vector3d> PositionOf(const PointParallax& p, const CameraModel& camera, const GroundPlane& ground) {
  const std::optional<Eigen::Vector3d> floor = ground.IntersectRay(camera.Unproject(Eigen::Vector2d(p.x.x, p.x.y)));
  if (!floor) return std::nullopt;
  return *floor / (1.0 + static_cast<double>(p.ratio));
}

namespace {

// Where a position (camera frame, m) dropped onto the floor appears.
std::optional<cv::Point2f> FootPixel(const Eigen::Vector3d& at, const CameraModel& camera, const GroundPlane& ground) {
  const Eigen::Vector3d foot = at - ground.HeightOf(at) * ground.normal;
  if (foot.z() <= 1e-6) return std::nullopt;
  const Eigen::Vector2d pixel = camera.Project(foot);
  return cv::Point2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
}

}  // namespace

std::optional<cv::Point2f> FootOf(const PointParallax& p, const CameraModel& camera, const GroundPlane& ground) {
  const std::optional<Eigen::Vector3d> at = PositionOf(p, camera, ground);
  if (!at) return std::nullopt;
  return FootPixel(*at, camera, ground);
}

namespace {

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

int64_t CellKey(int cx, int cy) { return (static_cast<int64_t>(cx) << 32) ^ static_cast<uint32_t>(cy); }

}  // namespace

RaisedPoints FindRaisedPoints(const std::vector<PointParallax>& points, const CameraModel& camera,
                              const GroundPlane& ground, const GeometryProposalOptions& options) {
  RaisedPoints raised;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!StandsAboveFloor(points[i], ground.distance, options)) continue;
    const std::optional<Eigen::Vector3d> at = PositionOf(points[i], camera, ground);
    if (!at) continue;
    raised.index.push_back(static_cast<int>(i));
    raised.position.push_back(*at);
  }
  return raised;
}

std::vector<std::vector<int>> ClusterRaisedPoints(const std::vector<PointParallax>& points,
                                                  const CameraModel& camera, const GroundPlane& ground,
                                                  float link_distance_px, const GeometryProposalOptions& options) {
  return ClusterRaisedPoints(points, FindRaisedPoints(points, camera, ground, options), link_distance_px, options);
}

std::vector<std::vector<int>> ClusterRaisedPoints(const std::vector<PointParallax>& points,
                                                  const RaisedPoints& raised_points, float link_distance_px,
                                                  const GeometryProposalOptions& options) {
  const std::vector<int>& raised = raised_points.index;
  const std::vector<Eigen::Vector3d>& where = raised_points.position;
  const float cell = std::max(link_distance_px, 1e-3f);
  std::unordered_map<int64_t, std::vector<int>> grid;  // cell -> positions in `raised`
  auto cell_of = [&](const cv::Point2f& x) {
    return std::pair<int, int>(static_cast<int>(std::floor(x.x / cell)), static_cast<int>(std::floor(x.y / cell)));
  };
  for (size_t k = 0; k < raised.size(); ++k) {
    const auto [cx, cy] = cell_of(points[raised[k]].x);
    grid[CellKey(cx, cy)].push_back(static_cast<int>(k));
  }
  std::vector<int> parent(raised.size());
  std::iota(parent.begin(), parent.end(), 0);
  const float d2 = link_distance_px * link_distance_px;
  for (size_t k = 0; k < raised.size(); ++k) {
    const cv::Point2f& x = points[raised[k]].x;
    const auto [cx, cy] = cell_of(x);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const auto it = grid.find(CellKey(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (int j : it->second) {
          if (j <= static_cast<int>(k)) continue;
          const cv::Point2f d = points[raised[j]].x - x;
          if (d.dot(d) > d2) continue;
          const double range = std::min(where[j].norm(), where[k].norm());
          if ((where[j] - where[k]).norm() > options.max_relative_gap * range) continue;
          parent[Find(parent, j)] = Find(parent, static_cast<int>(k));
        }
      }
    }
  }
  std::unordered_map<int, std::vector<int>> by_root;
  for (size_t k = 0; k < raised.size(); ++k) by_root[Find(parent, static_cast<int>(k))].push_back(raised[k]);
  std::vector<std::vector<int>> clusters;
  for (auto& [root, members] : by_root) {
    if (static_cast<int>(members.size()) >= options.min_points) clusters.push_back(std::move(members));
  }
  // Decreasing size, ties by first index: independent of the hash map's order.
  for (auto& c : clusters) std::sort(c.begin(), c.end());
  std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  return clusters;
}

std::vector<cv::Rect2f> ProposeFromGeometry(const std::vector<PointParallax>& points, const CameraModel& camera,
                                            const GroundPlane& ground, cv::Size image_size,
                                            const GeometryProposalOptions& options,
                                            const ProposalOptions& proposal_options) {
  std::vector<cv::Rect2f> boxes;
  const cv::Rect2f image(0.f, 0.f, static_cast<float>(image_size.width), static_cast<float>(image_size.height));
  const float min_area = MinBoxArea(proposal_options, image_size);
  const float max_area = options.max_area_share * image.area();
  auto add = [&](cv::Rect2f box) {
    box &= image;
    if (box.area() <= 0 || box.area() > max_area) return;
    if (!WithinSizeLimits(box.width, box.height, proposal_options, min_area)) return;
    for (const cv::Rect2f& b : boxes) {
      if (BoxIoU(b, box) >= options.max_iou) return;
    }
    boxes.push_back(box);
  };
  struct Extent {
    float x0 = std::numeric_limits<float>::max(), y0 = x0, x1 = -x0, y1 = -x0;
    void Add(float x, float y) {
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    cv::Rect2f Box(float m) const { return cv::Rect2f(x0 - m, y0 - m, x1 - x0 + 1 + 2 * m, y1 - y0 + 1 + 2 * m); }
  };
  // The raised points and their feet once, for every link distance.
  const RaisedPoints raised_points = FindRaisedPoints(points, camera, ground, options);
  std::unordered_map<int, float> foot_y;
  for (size_t k = 0; k < raised_points.index.size(); ++k) {
    const std::optional<cv::Point2f> foot = FootPixel(raised_points.position[k], camera, ground);
    if (foot) foot_y[raised_points.index[k]] = foot->y;
  }
  for (float share : options.link_distances) {
    const float link = share * static_cast<float>(image_size.width);
    for (const std::vector<int>& cluster : ClusterRaisedPoints(points, raised_points, link, options)) {
      Extent raised;
      std::vector<float> feet_y;
      for (int i : cluster) {
        raised.Add(points[i].x.x, points[i].x.y);
        const auto foot = foot_y.find(i);
        if (foot != foot_y.end()) feet_y.push_back(foot->second);
      }
      const cv::Rect2f box = raised.Box(options.margin_px);
      add(box);
      // The feet of the top edge mark the floor contact; noisy heights and
      // points of what stands behind put some feet far below it, hence the
      // quantiles rather than the lowest foot.
      for (float q : options.foot_quantiles) {
        if (feet_y.empty()) break;
        const float bottom = Quantile(feet_y, q) + options.margin_px;
        if (bottom > box.y + box.height) add(cv::Rect2f(box.x, box.y, box.width, bottom - box.y));
      }
    }
  }
  return boxes;
}

}  // namespace org::detect
