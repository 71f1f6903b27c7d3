#include "detect/geometry_proposals.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "detect/probability_map.h"
#include "tests/support/pinhole_rig.h"

namespace org::detect {
namespace {

using org::testing::PinholeRig;

// A point of the camera frame as the tracker and the parallax stage would
// give it: exact ratio Z_floor / Z_point - 1 along its ray, |v| = 5 px.
PointParallax PointAt(const PinholeRig& rig, const Eigen::Vector3d& p_in_cam) {
  const Eigen::Vector2d pixel = rig.camera.Project(p_in_cam);
  const Eigen::Vector3d ray = rig.camera.Unproject(pixel);
  PointParallax p;
  p.x = cv::Point2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
  p.tracked = true;
  p.fb_error = 1.f;
  p.ratio_weight = 25.f;
  const auto floor = rig.ground.IntersectRay(ray);
  p.ratio = floor ? static_cast<float>(floor->z() / p_in_cam.z() - 1.0) : 0.f;
  return p;
}

// The edges of a box's top face (the sides near the floor give no tracked
// point above min_height, and a cube's side faces often none at all),
// sampled every centimetre, base frame (x forward, z up) -> camera frame.
std::vector<PointParallax> TopFaceOfBox(const PinholeRig& rig, double x0, double x1, double y0, double y1,
                                        double top) {
  std::vector<PointParallax> points;
  const Rigid3 camera_from_base = rig.base_from_camera.Inverse();
  auto add = [&](double x, double y) { points.push_back(PointAt(rig, camera_from_base * Eigen::Vector3d(x, y, top))); };
  for (double x = x0; x <= x1 + 1e-9; x += 0.01) {
    add(x, y0);
    add(x, y1);
  }
  for (double y = y0; y <= y1 + 1e-9; y += 0.01) {
    add(x0, y);
    add(x1, y);
  }
  return points;
}

// The image box of the whole obstacle: its eight corners projected.
cv::Rect2f ProjectedBox(const PinholeRig& rig, double x0, double x1, double y0, double y1, double top) {
  const Rigid3 camera_from_base = rig.base_from_camera.Inverse();
  float u0 = 1e9f, v0 = 1e9f, u1 = -1e9f, v1 = -1e9f;
  for (double x : {x0, x1}) {
    for (double y : {y0, y1}) {
      for (double z : {0.0, top}) {
        const Eigen::Vector2d q = rig.camera.Project(camera_from_base * Eigen::Vector3d(x, y, z));
        u0 = std::min(u0, static_cast<float>(q.x()));
        u1 = std::max(u1, static_cast<float>(q.x()));
        v0 = std::min(v0, static_cast<float>(q.y()));
        v1 = std::max(v1, static_cast<float>(q.y()));
      }
    }
  }
  return cv::Rect2f(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
}

TEST(GeometryProposals, PointsStandAboveTheFloorByTheirParallaxHeight) {
  GeometryProposalOptions o;
  PointParallax p;
  p.tracked = true;
  p.fb_error = 1.f;
  p.ratio_weight = 25.f;  // |v| = 5 px
  p.ratio = 0.25f;        // h = 0.5 * 0.25 / 1.25 = 0.1 m, 1.25 px along the line
  EXPECT_TRUE(StandsAboveFloor(p, 0.5, o));
  PointParallax q = p;
  q.ratio = -0.25f;  // a reflection
  EXPECT_FALSE(StandsAboveFloor(q, 0.5, o));
  q = p;
  q.ratio_weight = 0.01f;  // |v| = 0.1 px: 0.025 px along the line is noise
  EXPECT_FALSE(StandsAboveFloor(q, 0.5, o));
  q = p;
  q.fb_error = 20.f;
  EXPECT_FALSE(StandsAboveFloor(q, 0.5, o));
  q = p;
  q.tracked = false;
  EXPECT_FALSE(StandsAboveFloor(q, 0.5, o));
  q = p;
  q.ratio = 0.015f;  // 7 mm
  EXPECT_FALSE(StandsAboveFloor(q, 0.5, o));
  q = p;
  q.ratio = 4.f;  // clipped: 0.4 m = 0.8 of the camera's height, a wall's
  EXPECT_FALSE(StandsAboveFloor(q, 0.5, o));
}

TEST(GeometryProposals, TheFeetOfTheTopFaceGiveTheObstaclesWholeBox) {
  const PinholeRig rig(0.5, 0.2);
  const cv::Size size(rig.camera.width, rig.camera.height);
  const std::vector<PointParallax> points = TopFaceOfBox(rig, 1.2, 1.4, -0.1, 0.1, 0.15);
  const cv::Rect2f truth = ProjectedBox(rig, 1.2, 1.4, -0.1, 0.1, 0.15);
  const std::vector<cv::Rect2f> boxes =
      ProposeFromGeometry(points, rig.camera, rig.ground, size, GeometryProposalOptions(), ProposalOptions());
  ASSERT_FALSE(boxes.empty());
  double best = 0;
  for (const cv::Rect2f& b : boxes) best = std::max(best, BoxIoU(b, truth));
  EXPECT_GT(best, 0.9);
  // The points alone give only the top face: the box that the feet extend.
  EXPECT_LT(BoxIoU(boxes.front(), truth), 0.6);
  EXPECT_LT(boxes.front().y + boxes.front().height, truth.y + truth.height - 20);
}

TEST(GeometryProposals, ReflectionsAndTheFloorProposeNothing) {
  const PinholeRig rig(0.5, 0.2);
  const cv::Size size(rig.camera.width, rig.camera.height);
  // The mirror image of the box: its top face 0.15 m below the floor.
  std::vector<PointParallax> points = TopFaceOfBox(rig, 1.2, 1.4, -0.1, 0.1, -0.15);
  const std::vector<PointParallax> floor = TopFaceOfBox(rig, 1.2, 1.4, -0.3, -0.1, 0.0);
  points.insert(points.end(), floor.begin(), floor.end());
  EXPECT_TRUE(ProposeFromGeometry(points, rig.camera, rig.ground, size, GeometryProposalOptions(), ProposalOptions())
                  .empty());
}

// Points adjacent in the image but far apart in depth (an obstacle's top
// edge against the furniture behind it) stay apart.
TEST(GeometryProposals, PointsAtOtherRangesAreNotLinked) {
  const PinholeRig rig(0.5, 0.2);
  std::vector<PointParallax> points;
  for (int row : {300, 304}) {
    for (int u = 200; u <= 260; u += 3) {
      const Eigen::Vector3d ray = rig.camera.Unproject(Eigen::Vector2d(u, row));
      const double floor_z = rig.ground.IntersectRay(ray)->z();
      const double share = row == 300 ? 0.8 : 0.5;  // 0.1 m and 0.25 m above the floor
      points.push_back(PointAt(rig, ray * (floor_z * share)));
    }
  }
  GeometryProposalOptions o;
  EXPECT_EQ(ClusterRaisedPoints(points, rig.camera, rig.ground, 10.f, o).size(), 2u);
  o.max_relative_gap = 10.f;
  const auto joined = ClusterRaisedPoints(points, rig.camera, rig.ground, 10.f, o);
  ASSERT_EQ(joined.size(), 1u);
  EXPECT_EQ(joined.front().size(), points.size());
  o.min_points = static_cast<int>(points.size()) + 1;
  EXPECT_TRUE(ClusterRaisedPoints(points, rig.camera, rig.ground, 10.f, o).empty());
}

TEST(GeometryProposals, OptionsAreChecked) {
  std::string why;
  EXPECT_TRUE(GeometryProposalOptions().Check(&why)) << why;
  GeometryProposalOptions o;
  o.link_distances = {};
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("link_distances"), std::string::npos);
  o = GeometryProposalOptions();
  o.max_height = o.min_height;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("max_height"), std::string::npos);
  o = GeometryProposalOptions();
  o.foot_quantiles = {1.5f};
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("foot_quantiles"), std::string::npos);
}

}  // namespace
}  // namespace org::detect
