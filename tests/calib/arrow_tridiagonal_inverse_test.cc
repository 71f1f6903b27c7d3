#include "calib/arrow_tridiagonal_inverse.h"

#include <random>

#include <gtest/gtest.h>

#include <Eigen/Dense>

namespace org::calib {
namespace {

// A random J with the problem's structure (rows on a few globals and one
// frame; rows on frames k, k+1 and some globals), N = J'J, both as blocks
// and dense.
struct Random {
  ArrowTridiagonal blocks;
  Eigen::MatrixXd dense;
};

Random RandomNormal(int g, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  const int p = g + 3 * m;
  std::vector<Eigen::VectorXd> rows;
  for (int k = 0; k < m; ++k) {
    for (int r = 0; r < 8; ++r) {  // "corners": globals + frame k
      Eigen::VectorXd j = Eigen::VectorXd::Zero(p);
      for (int i = 0; i < g; ++i) j(i) = gauss(rng);
      for (int i = 0; i < 3; ++i) j(g + 3 * k + i) = gauss(rng);
      rows.push_back(j);
    }
    if (k + 1 < m) {  // "odometry": frames k, k+1 and the last global
      for (int r = 0; r < 3; ++r) {
        Eigen::VectorXd j = Eigen::VectorXd::Zero(p);
        for (int i = 0; i < 6; ++i) j(g + 3 * k + i) = gauss(rng);
        j(g - 1) = gauss(rng);
        rows.push_back(j);
      }
    }
  }
  Random out;
  out.dense = Eigen::MatrixXd::Zero(p, p);
  for (const Eigen::VectorXd& j : rows) out.dense += j * j.transpose();
  out.blocks = ArrowTridiagonal::Zero(g, m);
  out.blocks.a = out.dense.topLeftCorner(g, g);
  for (int k = 0; k < m; ++k) {
    out.blocks.c[static_cast<size_t>(k)] = out.dense.block(0, g + 3 * k, g, 3);
    out.blocks.d[static_cast<size_t>(k)] = out.dense.block(g + 3 * k, g + 3 * k, 3, 3);
    if (k + 1 < m) out.blocks.u[static_cast<size_t>(k)] = out.dense.block(g + 3 * k, g + 3 * k + 3, 3, 3);
  }
  return out;
}

TEST(ArrowTridiagonalInverse, SelectedBlocksEqualTheDenseInverse) {
  for (const auto& [g, m] : {std::pair{14, 40}, std::pair{3, 1}, std::pair{5, 2}}) {
    const Random r = RandomNormal(g, m, 7 + g + m);
    const Eigen::MatrixXd dense = r.dense.inverse();
    const auto s = InvertArrowTridiagonal(r.blocks);
    ASSERT_TRUE(s.has_value());
    const double tol = 1e-9 * dense.cwiseAbs().maxCoeff();
    EXPECT_LT((s->aa - dense.topLeftCorner(g, g)).cwiseAbs().maxCoeff(), tol);
    for (int k = 0; k < m; ++k) {
      EXPECT_LT((s->ak[k] - dense.block(0, g + 3 * k, g, 3)).cwiseAbs().maxCoeff(), tol) << k;
      EXPECT_LT((s->kk[k] - dense.block(g + 3 * k, g + 3 * k, 3, 3)).cwiseAbs().maxCoeff(), tol) << k;
      if (k + 1 < m) {
        EXPECT_LT((s->next[k] - dense.block(g + 3 * k, g + 3 * k + 3, 3, 3)).cwiseAbs().maxCoeff(), tol) << k;
      }
    }
  }
}

TEST(ArrowTridiagonalInverse, SingularIsRefused) {
  Random r = RandomNormal(4, 5, 3);
  r.blocks.d[2].setZero();  // frame 2 touched by nothing
  r.blocks.c[2].setZero();
  r.blocks.u[1].setZero();
  r.blocks.u[2].setZero();
  EXPECT_FALSE(InvertArrowTridiagonal(r.blocks).has_value());
}

}  // namespace
}  // namespace org::calib
