#include "detect/floor_position.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/ground_plane.h"
#include "core/rigid3.h"

namespace org::detect {
namespace {

// A robot camera at height `height` on the base's x axis 0.1 m ahead of the
// base origin, pitched down by `pitch`: camera z = (cos p, 0, -sin p),
// x = -base y (right), y = z x x (down).
struct Rig {
  CameraModel camera;
  Rigid3 base_from_camera;

  Rig(double height, double pitch, double focal) {
    camera.width = 640;
    camera.height = 360;
    camera.fx = camera.fy = focal;
    camera.cx = 320;
    camera.cy = 180;
    const Eigen::Vector3d z(std::cos(pitch), 0, -std::sin(pitch)), x(0, -1, 0);
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    base_from_camera = Rigid3(R, Eigen::Vector3d(0.1, 0, height));
  }
  Eigen::Vector2d Pixel(const Eigen::Vector3d& in_base) const {
    return camera.Project(base_from_camera.Inverse() * in_base);
  }
  // The pixel box of an obstacle standing at (x, y) on the floor, `size`
  // wide and high, whose bottom centre is its front contact point.
  cv::Rect BoxOf(double x, double y, double size) const {
    const Eigen::Vector2d bottom = Pixel({x, y, 0}), left = Pixel({x, y + size / 2, 0});
    const Eigen::Vector2d right = Pixel({x, y - size / 2, 0}), top = Pixel({x, y, size});
    const int x0 = static_cast<int>(std::lround(left.x())), x1 = static_cast<int>(std::lround(right.x()));
    const int y0 = static_cast<int>(std::lround(top.y())), y1 = static_cast<int>(std::lround(bottom.y()));
    return cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }
};

// The point of the features: the same obstacle seen from two rigs (another
// camera height, pitch and focal length) sits in very different image rows
// but at the same floor distance, bearing and metric size.
TEST(FloorPosition, SameObstacleFromTwoRigsGivesTheSameFeatures) {
  const Rig low(0.40, 15 * M_PI / 180, 500), high(0.62, 28 * M_PI / 180, 560);
  const double x = 1.6, y = 0.25, size = 0.12;
  const cv::Rect box_low = low.BoxOf(x, y, size), box_high = high.BoxOf(x, y, size);
  // The image-position feature cy / H differs by more than a tenth of the image.
  EXPECT_GT(std::abs((box_low.y + box_low.height / 2.0) - (box_high.y + box_high.height / 2.0)) / 360.0, 0.1);

  for (const Rig* rig : {&low, &high}) {
    const FloorPosition floor(rig->camera, GroundPlaneFromExtrinsics(rig->base_from_camera));
    const FloorPositionFeatures f = floor.Of(rig == &low ? box_low : box_high);
    EXPECT_NEAR(f[0], x - 0.1, 0.03) << "floor distance from the camera's foot";
    EXPECT_NEAR(f[1], std::atan2(-y, x - 0.1), 0.01) << "bearing: the obstacle is to the left";
    EXPECT_NEAR(f[2], size, 0.15 * size) << "metric width";
    EXPECT_NEAR(f[3], size, 0.3 * size) << "metric height";
  }
}

// Exact values for a level camera 1 m above the floor (n = (0, -1, 0),
// d = 1): the pixel f rows below the principal point sees the floor 1 m
// ahead at a slant range of sqrt(2).
TEST(FloorPosition, LevelCameraExactValues) {
  CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 200;
  camera.cx = 320;
  camera.cy = 40;
  GroundPlane ground;
  ground.normal = Eigen::Vector3d(0, -1, 0);
  ground.distance = 1.0;
  const FloorPosition floor(camera, ground);
  const FloorPositionFeatures f = floor.Of(cv::Rect(310, 220, 20, 20));  // bottom centre (320, 240)
  EXPECT_NEAR(f[0], 1.0, 1e-6);
  EXPECT_NEAR(f[1], 0.0, 1e-6);
  EXPECT_NEAR(f[2], 20 * std::sqrt(2.0) / 200, 1e-6);
  EXPECT_NEAR(f[3], 20 * std::sqrt(2.0) / 200, 1e-6);
  // Right of the axis: bearing atan(x / z) = atan(0.5), positive.
  EXPECT_NEAR(floor.Of(cv::Rect(410, 220, 20, 20))[1], std::atan(0.5), 1e-6);
}

// A box whose bottom is at or above the horizon (a wall, a door) never meets
// the floor: it is "as far as it gets", and its size is taken at that range.
TEST(FloorPosition, BoxAboveTheHorizonIsAtTheMaximumDistance) {
  const Rig rig(0.5, 10 * M_PI / 180, 500);
  const FloorPosition floor(rig.camera, GroundPlaneFromExtrinsics(rig.base_from_camera));
  const FloorPositionFeatures f = floor.Of(cv::Rect(300, 10, 40, 30));
  EXPECT_FLOAT_EQ(f[0], static_cast<float>(kMaxFloorDistance));
  EXPECT_NEAR(f[2], 40 * kMaxFloorDistance / 500, 1e-4);
  EXPECT_TRUE(std::isfinite(f[1]));
  // Lower in the image means nearer.
  EXPECT_LT(floor.Of(cv::Rect(300, 300, 40, 30))[0], floor.Of(cv::Rect(300, 250, 40, 30))[0]);
}

}  // namespace
}  // namespace org::detect
