#include "calib/reprojection_cost.h"

#include <random>

#include <gtest/gtest.h>

namespace org::calib {
namespace {

CameraModel Radtan() {
  CameraModel c;
  c.type = CameraModelType::kPinholeRadtan;
  c.width = 1280;
  c.height = 720;
  c.fx = 910.5;
  c.fy = 905.25;
  c.cx = 641.3;
  c.cy = 362.7;
  c.distortion = {-0.28, 0.09, 0.0012, -0.0007, -0.012};
  return c;
}

CameraModel Equidistant() {
  CameraModel c = Radtan();
  c.type = CameraModelType::kPinholeEquidistant;
  c.distortion = {0.05, -0.012, 0.003, -0.0006};
  return c;
}

void ExpectSameAsCameraModel(const CameraModel& camera, int num_distortion) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-1.0, 1.0), z(0.3, 4.0);
  const std::vector<double> block = PackIntrinsics(camera, num_distortion);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(xy(rng), 0.6 * xy(rng), z(rng));
    double pixel[2];
    ProjectWithIntrinsics(camera.type, block.data(), num_distortion, p.data(), pixel);
    const Eigen::Vector2d expected = camera.Project(p);
    EXPECT_NEAR(pixel[0], expected.x(), 1e-9);
    EXPECT_NEAR(pixel[1], expected.y(), 1e-9);
  }
  // On the optical axis (equidistant r -> 0 limit).
  const Eigen::Vector3d axis(0, 0, 2);
  double pixel[2];
  ProjectWithIntrinsics(camera.type, block.data(), num_distortion, axis.data(), pixel);
  EXPECT_NEAR(pixel[0], camera.cx, 1e-12);
  EXPECT_NEAR(pixel[1], camera.cy, 1e-12);
}

TEST(ReprojectionCost, RadtanMatchesCameraModel) { ExpectSameAsCameraModel(Radtan(), 5); }

TEST(ReprojectionCost, RadtanWithoutK3MatchesCameraModel) {
  CameraModel c = Radtan();
  c.distortion.resize(4);
  ExpectSameAsCameraModel(c, 4);
}

TEST(ReprojectionCost, EquidistantMatchesCameraModel) { ExpectSameAsCameraModel(Equidistant(), 4); }

TEST(ReprojectionCost, ResidualIsProjectionMinusObservation) {
  const CameraModel camera = Radtan();
  const Eigen::Vector3d p_in_target(0.1, -0.05, 0.0);
  const Eigen::Vector2d observed(600, 300);
  std::unique_ptr<ceres::CostFunction> cost(MakeCornerCost(camera.type, 5, p_in_target, observed));
  const std::vector<double> block = PackIntrinsics(camera, 5);
  const double pose[6] = {0.1, -0.2, 0.05, 0.02, 0.03, 1.2};
  const double* params[2] = {block.data(), pose};
  double residual[2];
  ASSERT_TRUE(cost->Evaluate(params, residual, nullptr));
  const Eigen::AngleAxisd aa(Eigen::Vector3d(0.1, -0.2, 0.05).norm(), Eigen::Vector3d(0.1, -0.2, 0.05).normalized());
  const Eigen::Vector3d p_in_cam = aa * p_in_target + Eigen::Vector3d(0.02, 0.03, 1.2);
  const Eigen::Vector2d expected = camera.Project(p_in_cam) - observed;
  EXPECT_NEAR(residual[0], expected.x(), 1e-9);
  EXPECT_NEAR(residual[1], expected.y(), 1e-9);
}

TEST(ReprojectionCost, JacobianMatchesFiniteDifferences) {
  const CameraModel camera = Equidistant();
  const Eigen::Vector3d p(0.3, -0.2, 1.5);
  Eigen::Vector2d pixel;
  const Eigen::MatrixXd jac = ProjectionJacobianWrtIntrinsics(camera, 4, p, &pixel);
  ASSERT_EQ(jac.rows(), 2);
  ASSERT_EQ(jac.cols(), 8);
  std::vector<double> block = PackIntrinsics(camera, 4);
  for (int k = 0; k < 8; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(block[k]));
    std::vector<double> plus = block, minus = block;
    plus[k] += h;
    minus[k] -= h;
    const CameraModel cp = UnpackIntrinsics(plus.data(), 4, camera.type, camera.width, camera.height);
    const CameraModel cm = UnpackIntrinsics(minus.data(), 4, camera.type, camera.width, camera.height);
    const Eigen::Vector2d d = (cp.Project(p) - cm.Project(p)) / (2 * h);
    EXPECT_NEAR(jac(0, k), d.x(), 1e-5 * std::max(1.0, std::abs(d.x())));
    EXPECT_NEAR(jac(1, k), d.y(), 1e-5 * std::max(1.0, std::abs(d.y())));
  }
  EXPECT_NEAR((pixel - camera.Project(p)).norm(), 0, 1e-9);
}

}  // namespace
}  // namespace org::calib
