#include "core/ground_homography.h"

#include <random>

#include <gtest/gtest.h>

#include "core/camera_model.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

// A camera 0.6 m above the floor, pitched down 20 degrees, looking along base x.
Rigid3 TestRig() {
  Eigen::Matrix3d base_from_cam_rot;
  // Camera z (forward) -> base x, camera x (right) -> base -y, camera y (down) -> base -z.
  base_from_cam_rot << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return Rigid3(Eigen::Matrix3d(base_from_cam_rot * pitch), Eigen::Vector3d(0.05, 0.01, 0.6));
}

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d K;
  K << 800, 0, 640, 0, 805, 360, 0, 0, 1;
  return K;
}

TEST(GroundHomography, MapsFloorPointsExactly) {
  const Rigid3 rig = TestRig();
  const GroundPlane ground = GroundPlaneFromExtrinsics(rig);
  const Rigid3 odom_from_base_t = PlanarPose(0.30, 0.05, 0.08);
  const Rigid3 odom_from_base_s = PlanarPose(0.10, 0.02, 0.02);
  const Eigen::Matrix3d K = TestK();
  const Eigen::Matrix3d H = GroundHomographyFromOdometry(K, odom_from_base_t, odom_from_base_s, rig, ground);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(1.5, 4.0), uy(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p_in_odom = odom_from_base_t * Eigen::Vector3d(ux(rng), uy(rng), 0.0);
    const Eigen::Vector3d p_t = (odom_from_base_t * rig).Inverse() * p_in_odom;
    const Eigen::Vector3d p_s = (odom_from_base_s * rig).Inverse() * p_in_odom;
    ASSERT_GT(p_t.z(), 0);
    ASSERT_NEAR(ground.HeightOf(p_t), 0.0, 1e-12);
    const Eigen::Vector2d x_t = (K * p_t).hnormalized();
    const Eigen::Vector2d x_s = (K * p_s).hnormalized();
    EXPECT_LT((ApplyHomography(H, x_t) - x_s).norm(), 1e-9);
  }
}

TEST(GroundHomography, ParallaxSignAboveAndBelowFloor) {
  const Rigid3 rig = TestRig();
  const GroundPlane ground = GroundPlaneFromExtrinsics(rig);
  const Rigid3 odom_from_base_t = PlanarPose(0.20, 0.0, 0.0);
  const Rigid3 odom_from_base_s = PlanarPose(0.0, 0.0, 0.0);  // robot moved forward 20 cm
  const Eigen::Matrix3d K = TestK();
  const Rigid3 s_from_t = RelativeCameraMotion(odom_from_base_t, odom_from_base_s, rig);
  const Eigen::Matrix3d H = GroundHomography(K, s_from_t, ground);
  const Eigen::Vector2d e = EpipoleInSource(K, s_from_t);
  for (double height : {0.1, -0.1}) {  // 10 cm above the floor, and its mirror image below
    const Eigen::Vector3d p_in_base_t(2.0, 0.2, height);
    const Eigen::Vector3d p_t = rig.Inverse() * p_in_base_t;
    const Eigen::Vector3d p_s = s_from_t * p_t;
    const Eigen::Vector2d x_t = (K * p_t).hnormalized();
    const Eigen::Vector2d a = (K * p_s).hnormalized();
    const Eigen::Vector2d g = ApplyHomography(H, x_t);
    const double rho = ParallaxRho(a, g, e);
    // a, g and e are collinear (the parallax lies on the epipolar line).
    const Eigen::Vector2d d1 = a - g, d2 = g - e;
    EXPECT_NEAR((d1.x() * d2.y() - d1.y() * d2.x()) / (d1.norm() * d2.norm()), 0.0, 1e-9);
    if (height > 0) {
      EXPECT_LT(rho, 0.0) << "above the floor: rho < 0";
    } else {
      EXPECT_GT(rho, 0.0) << "below the floor (reflection): rho > 0";
    }
  }
}

TEST(GroundPlane, FromExtrinsicsIsUnitAndHeight) {
  const GroundPlane g = GroundPlaneFromExtrinsics(TestRig());
  EXPECT_NEAR(g.normal.norm(), 1.0, 1e-12);
  EXPECT_NEAR(g.distance, 0.6, 1e-12);
  EXPECT_EQ(g.Validate(), "");
  EXPECT_LT(g.normal.y(), 0.0);  // up is -y in a camera looking forward
}

}  // namespace
}  // namespace org
