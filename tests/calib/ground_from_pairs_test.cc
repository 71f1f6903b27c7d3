#include "calib/ground_from_pairs.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/calib/rig_synthetic.h"

namespace org::calib {
namespace {

using testing::kDeg;
using testing::MakeGroundPairs;
using testing::SyntheticRig;

// The paper's setting: an ORG-like 1920 x 1080 camera 0.6 m above the floor,
// pitched 20 deg down; pixel noise is relative to that resolution.
SyntheticRig GroundRig() {
  SyntheticRig rig;
  rig.camera = testing::OrgLikeCamera();
  rig.angles = {1.0 * kDeg, 20.0 * kDeg, -1.0 * kDeg};
  rig.translation = Eigen::Vector3d(0.1, 0.02, 0.6);
  return rig;
}

const Rigid3 kPoseA = PlanarPose(0, 0, 0);
// The robot backs up and turns: floor points all over image a stay in view.
const Rigid3 kPoseB = PlanarPose(-0.8, 0.05, 8 * kDeg);

TEST(GroundFromPairs, FourExactPairsAreExact) {
  const auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 4, 0.0);
  ASSERT_EQ(g.input.pairs.size(), 4u);
  const GroundFromPairsResult r = EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
  EXPECT_LT((r.ground.normal - g.truth.normal).norm(), 1e-6);
  EXPECT_NEAR(r.ground.distance, g.truth.distance, 1e-6);
  EXPECT_TRUE(r.distance_from_motion);
  EXPECT_LT(r.rms_px, 1e-6);
}

TEST(GroundFromPairs, EightNoisyPairsWithinTolerance) {
  for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 8, 1.0, seed);
    ASSERT_EQ(g.input.pairs.size(), 8u);
    const GroundFromPairsResult r = EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
    std::printf("seed %d: normal off %.3f deg (sigma %.3f), d off %.2f %% (sigma %.2f mm)\n", static_cast<int>(seed),
                NormalAngle(r.ground, g.truth) / kDeg, r.normal_sigma_deg,
                100 * (r.ground.distance - g.truth.distance) / g.truth.distance, 1000 * r.distance_sigma_m);
    EXPECT_LT(NormalAngle(r.ground, g.truth) / kDeg, 0.3) << "seed " << seed;
    EXPECT_NEAR(r.ground.distance, g.truth.distance, 0.01 * g.truth.distance) << "seed " << seed;
    EXPECT_TRUE(r.refined);
    EXPECT_GT(r.normal_sigma_deg, 0.0);
    EXPECT_GT(r.distance_sigma_m, 0.0);
    EXPECT_EQ(r.residual_px.size(), 8u);
    EXPECT_LT(r.rms_px, 2.0);
  }
}

// The reported sigmas must describe the spread of the estimates: over many
// seeds of +-1 px uniform marking noise (sigma 1/sqrt(3) px), the estimated
// pixel noise, the RMS errors of n and d and the 2-sigma coverage.
TEST(GroundFromPairs, ReportedSigmaCoversTheSpreadOverSeeds) {
  const int kSeeds = 120;
  double sum_s2 = 0, sum_angle2 = 0, sum_sigma_angle2 = 0, sum_d2 = 0, sum_sigma_d2 = 0;
  int angle_covered = 0, d_covered = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 8, 1.0, 1000 + seed);
    ASSERT_EQ(g.input.pairs.size(), 8u);
    const GroundFromPairsResult r = EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
    ASSERT_GT(r.normal_sigma_deg, 0.0) << "seed " << seed;
    ASSERT_GT(r.distance_sigma_m, 0.0) << "seed " << seed;
    ASSERT_GT(r.pixel_sigma_px, 0.0) << "seed " << seed;
    EXPECT_EQ(r.sigma_dof, 2 * r.num_inliers - 3);
    const double angle = NormalAngle(r.ground, g.truth) / kDeg;
    const double d_err = r.ground.distance - g.truth.distance;
    sum_s2 += r.pixel_sigma_px * r.pixel_sigma_px;
    sum_angle2 += angle * angle;
    sum_sigma_angle2 += r.normal_sigma_deg * r.normal_sigma_deg;
    sum_d2 += d_err * d_err;
    sum_sigma_d2 += r.distance_sigma_m * r.distance_sigma_m;
    angle_covered += angle <= 2 * r.normal_sigma_deg;
    d_covered += std::abs(d_err) <= 2 * r.distance_sigma_m;
  }
  const double pixel_sigma = std::sqrt(sum_s2 / kSeeds);
  const double angle_ratio = std::sqrt(sum_angle2 / sum_sigma_angle2);
  const double d_ratio = std::sqrt(sum_d2 / sum_sigma_d2);
  std::printf("%d seeds: pixel sigma %.3f px (uniform +-1 px: %.3f); RMS error / RMS reported sigma: normal %.2f, "
              "d %.2f; within 2 sigma: normal %d, d %d\n",
              kSeeds, pixel_sigma, 1 / std::sqrt(3.0), angle_ratio, d_ratio, angle_covered, d_covered);
  EXPECT_NEAR(pixel_sigma, 1 / std::sqrt(3.0), 0.1);
  EXPECT_GT(angle_ratio, 0.7);
  EXPECT_LT(angle_ratio, 1.4);
  EXPECT_GT(d_ratio, 0.7);
  EXPECT_LT(d_ratio, 1.4);
  EXPECT_GE(angle_covered, 0.85 * kSeeds);
  EXPECT_GE(d_covered, 0.85 * kSeeds);
}

TEST(GroundFromPairs, DecompositionMatchesOdometry) {
  const auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 6, 0.0);
  const GroundFromPairsResult r = EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
  ASSERT_GE(r.chosen, 0);
  const HomographyDecomposition& d = r.decompositions[r.chosen];
  EXPECT_LT(d.rotation_error_deg, 1e-4);
  EXPECT_LT(d.translation_angle_deg, 1e-3);
  EXPECT_LT((d.normal - g.truth.normal).norm(), 1e-5);
  EXPECT_GE(r.decompositions.size(), 2u);
}

TEST(GroundFromPairs, RansacRejectsAMisclickedPair) {
  auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 10, 0.5);
  ASSERT_EQ(g.input.pairs.size(), 10u);
  g.input.pairs[3].pixel_b += Eigen::Vector2d(40, -25);
  const GroundFromPairsResult r = EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
  EXPECT_FALSE(r.inlier[3]);
  EXPECT_GE(r.num_inliers, 8);
  EXPECT_GT(r.residual_px[3], 20.0);
  EXPECT_LT(NormalAngle(r.ground, g.truth) / kDeg, 0.3);
}

TEST(GroundFromPairs, WithoutPosesUsesAssumptionAndGivenHeight) {
  auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 6, 0.0);
  g.input.cam_b_from_cam_a.reset();
  EXPECT_THROW(EstimateGroundFromPairs(g.input, GroundFromPairsOptions{}), Error);
  g.input.known_distance = 0.6;
  const GroundFromPairsResult r = EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
  EXPECT_LT(NormalAngle(r.ground, g.truth) / kDeg, 1e-3);
  EXPECT_DOUBLE_EQ(r.ground.distance, 0.6);
  EXPECT_NE(r.selection.find("assumption"), std::string::npos);
  EXPECT_FALSE(r.warnings.empty());
}

TEST(GroundFromPairs, CollinearPointsAreRefused) {
  auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 6, 0.0);
  const Rigid3 b_from_a = *g.input.cam_b_from_cam_a;
  g.input.pairs.clear();
  for (int i = 0; i < 6; ++i) {  // a line of floor points straight ahead
    const Eigen::Vector2d pa(120 + 70 * i, 300 + 20 * i);
    const Eigen::Vector3d X = *g.truth.IntersectRay(g.input.camera.Unproject(pa));
    g.input.pairs.push_back({pa, g.input.camera.Project(b_from_a * X)});
  }
  try {
    EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
    FAIL() << "collinear points accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
  }
}

TEST(GroundFromPairs, IdenticalPosesAreRefused) {
  auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseA, 6, 0.0);
  ASSERT_GE(g.input.pairs.size(), 4u);
  try {
    EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
    FAIL() << "identical poses accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("same"), std::string::npos) << e.what();
  }
  // Without poses, the homography is a pure rotation (identity).
  g.input.cam_b_from_cam_a.reset();
  g.input.known_distance = 0.6;
  try {
    EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
    FAIL() << "pure rotation accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rotation"), std::string::npos) << e.what();
  }
}

TEST(GroundFromPairs, TooFewPairs) {
  auto g = MakeGroundPairs(GroundRig(), kPoseA, kPoseB, 3, 0.0);
  EXPECT_THROW(EstimateGroundFromPairs(g.input, GroundFromPairsOptions{}), Error);
}

TEST(GroundFromPairs, OptionsCheck) {
  GroundFromPairsOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.ransac_threshold_px = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("ransac"), std::string::npos);
}

}  // namespace
}  // namespace org::calib
