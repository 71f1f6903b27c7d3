#include "annotate/pair_homography.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace org::annotate {
namespace {

std::vector<GroundPointPair> PairsUnder(const Eigen::Matrix3d& h, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 640), v(240, 480);
  std::vector<GroundPointPair> pairs;
  for (int i = 0; i < n; ++i) {
    GroundPointPair p;
    p.pixel_a = Eigen::Vector2d(u(rng), v(rng));
    p.pixel_b = (h * p.pixel_a.homogeneous()).hnormalized();
    pairs.push_back(p);
  }
  return pairs;
}

Eigen::Matrix3d TestH() {
  Eigen::Matrix3d h;
  h << 1.1, 0.05, -20, -0.02, 1.2, 15, 1e-4, 3e-4, 1;
  return h;
}

TEST(PairHomographyTest, ExactPairsFitWithZeroError) {
  const auto fit = FitPairHomography(PairsUnder(TestH(), 8, 1));
  ASSERT_TRUE(fit);
  // OpenCV's fit stops at ~1e-5 px; far below a click's precision.
  EXPECT_LT((fit->b_from_a - TestH()).cwiseAbs().maxCoeff(), 1e-3);
  for (double e : fit->transfer_errors) EXPECT_LT(e, 1e-3);
  EXPECT_LT(fit->rms, 1e-3);
}

TEST(PairHomographyTest, BadClickStandsOut) {
  auto pairs = PairsUnder(TestH(), 7, 2);
  pairs[3].pixel_b += Eigen::Vector2d(12, -5);
  const auto fit = FitPairHomography(pairs);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->transfer_errors[3], 13.0, 1e-3);
  for (int i = 0; i < 7; ++i) {
    if (i != 3) {
      EXPECT_LT(fit->transfer_errors[i], 1e-3) << i;
    }
    EXPECT_EQ(fit->inliers[i], i != 3) << i;
  }
}

TEST(PairHomographyTest, TooFewOrDegenerate) {
  std::string why;
  EXPECT_FALSE(FitPairHomography(PairsUnder(TestH(), 3, 3), &why));
  EXPECT_THAT(why, ::testing::HasSubstr("at least 4"));
  std::vector<GroundPointPair> line(5);
  for (int i = 0; i < 5; ++i) {
    line[i].pixel_a = Eigen::Vector2d(i * 10.0, i * 10.0);
    line[i].pixel_b = Eigen::Vector2d(i * 10.0, i * 10.0);
  }
  EXPECT_FALSE(FitPairHomography(line, &why));
}

}  // namespace
}  // namespace org::annotate
