#include "core/rigid3.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/test_dir.h"

namespace org {
namespace {

Rigid3 RandomRigid(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return Rigid3(q, Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

TEST(Rigid3, ComposesRightToLeftAndInverts) {
  std::mt19937 rng(1);
  for (int i = 0; i < 50; ++i) {
    const Rigid3 a_from_b = RandomRigid(rng);
    const Rigid3 b_from_c = RandomRigid(rng);
    const Eigen::Vector3d p_in_c(0.3, -1.2, 2.5);
    EXPECT_THAT((a_from_b * b_from_c) * p_in_c, EigenNear(a_from_b * (b_from_c * p_in_c), 1e-12));
    EXPECT_THAT(a_from_b.Inverse() * (a_from_b * p_in_c), EigenNear(p_in_c, 1e-12));
    const Rigid3 identity = a_from_b * a_from_b.Inverse();
    EXPECT_THAT(identity.translation, EigenNear(Eigen::Vector3d::Zero().eval(), 1e-12));
    EXPECT_NEAR(AngleBetween(identity.rotation, Eigen::Quaterniond::Identity()), 0.0, 1e-7);
    // Matrix forms agree with the operator.
    const Eigen::Vector4d h = a_from_b.Matrix4() * p_in_c.homogeneous();
    EXPECT_THAT(Eigen::Vector3d(h.head<3>()), EigenNear(a_from_b * p_in_c, 1e-12));
    EXPECT_THAT(Eigen::Vector3d(a_from_b.Matrix3x4() * p_in_c.homogeneous()), EigenNear(a_from_b * p_in_c, 1e-12));
    EXPECT_NEAR(a_from_b.rotation.norm(), 1.0, 1e-15);
  }
}

TEST(Rigid3, FormatsConventionTaB) {
  // T_a_b with b's origin at (1, 2, 3) in a and b rotated 90 degrees about z:
  // b's x axis is a's y axis.
  const Rigid3 a_from_b(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                        Eigen::Vector3d(1, 2, 3));
  EXPECT_THAT(a_from_b * Eigen::Vector3d(0, 0, 0), EigenNear(Eigen::Vector3d(1, 2, 3), 1e-15));
  EXPECT_THAT(a_from_b * Eigen::Vector3d(1, 0, 0), EigenNear(Eigen::Vector3d(1, 3, 3), 1e-15));
}

TEST(Rigid3, PlanarPoseAndYaw) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.0, M_PI}) {
    const Rigid3 p = PlanarPose(1.5, -0.5, yaw);
    EXPECT_NEAR(YawOf(p.rotation), yaw, 1e-12);
    EXPECT_EQ(p.translation, Eigen::Vector3d(1.5, -0.5, 0.0));
    // Forward (base x) points along the yaw in the odometry frame.
    EXPECT_THAT(Eigen::Vector3d(p.rotation * Eigen::Vector3d::UnitX()),
                EigenNear(Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0), 1e-12));
  }
  EXPECT_NEAR(AngleBetween(PlanarPose(0, 0, 0.2).rotation, PlanarPose(0, 0, -0.3).rotation), 0.5, 1e-12);
}

TEST(Rigid3, NormalizesGivenRotation) {
  const Rigid3 r(Eigen::Quaterniond(2, 0, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(r.rotation.norm(), 1.0, 1e-15);
  Eigen::Matrix3d m = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_THAT(Rigid3(m, Eigen::Vector3d::Zero()).RotationMatrix(), EigenNear(m, 1e-12));
}

}  // namespace
}  // namespace org
