#include "calib/arrow_tridiagonal_inverse.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace org::calib {
namespace {

using Mat3 = Eigen::Matrix3d;
using MatG3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

// Inverse of a symmetric positive definite 3x3 block; false if it is not.
bool InvertSpd(const Mat3& m, Mat3* inverse) {
  const Eigen::LLT<Mat3> llt(m);
  if (llt.info() != Eigen::Success) return false;
  *inverse = llt.solve(Mat3::Identity());
  return true;
}

}  // namespace

ArrowTridiagonal ArrowTridiagonal::Zero(int g, int m) {
  ArrowTridiagonal n;
  n.a = Eigen::MatrixXd::Zero(g, g);
  n.c.assign(static_cast<size_t>(m), MatG3::Zero(g, 3));
  n.d.assign(static_cast<size_t>(m), Mat3::Zero());
  n.u.assign(static_cast<size_t>(m > 0 ? m - 1 : 0), Mat3::Zero());
  return n;
}

std::optional<ArrowTridiagonalInverse> InvertArrowTridiagonal(const ArrowTridiagonal& n) {
  const size_t m = n.d.size();
  const Eigen::Index g = n.a.rows();
  // Forward and backward pivots of D, as inverses.
  std::vector<Mat3> delta_inv(m), gamma_inv(m);
  for (size_t k = 0; k < m; ++k) {
    Mat3 delta = n.d[k];
    if (k > 0) delta -= n.u[k - 1].transpose() * delta_inv[k - 1] * n.u[k - 1];
    if (!InvertSpd(delta, &delta_inv[k])) return std::nullopt;
  }
  for (size_t k = m; k-- > 0;) {
    Mat3 gamma = n.d[k];
    if (k + 1 < m) gamma -= n.u[k] * gamma_inv[k + 1] * n.u[k].transpose();
    if (!InvertSpd(gamma, &gamma_inv[k])) return std::nullopt;
  }
  // The blocks of D^-1.
  std::vector<Mat3> d_kk(m), d_next(m > 0 ? m - 1 : 0);
  for (size_t k = 0; k < m; ++k) {
    Mat3 p = n.d[k];
    if (k > 0) p -= n.u[k - 1].transpose() * delta_inv[k - 1] * n.u[k - 1];
    if (k + 1 < m) p -= n.u[k] * gamma_inv[k + 1] * n.u[k].transpose();
    if (!InvertSpd(p, &d_kk[k])) return std::nullopt;
  }
  for (size_t k = 0; k + 1 < m; ++k) d_next[k] = -delta_inv[k] * n.u[k] * d_kk[k + 1];

  // X = D^-1 C' by forward and back substitution (3 x g blocks).
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> x(m);
  for (size_t k = 0; k < m; ++k) {
    x[k] = n.c[k].transpose();
    if (k > 0) x[k] -= n.u[k - 1].transpose() * delta_inv[k - 1] * x[k - 1];
  }
  for (size_t k = m; k-- > 0;) {
    if (k + 1 < m) x[k] -= n.u[k] * x[k + 1];
    x[k] = delta_inv[k] * x[k];
  }
  // The Schur complement onto the globals.
  Eigen::MatrixXd t = n.a;
  for (size_t k = 0; k < m; ++k) t -= n.c[k] * x[k];
  ArrowTridiagonalInverse s;
  if (g > 0) {
    const Eigen::LLT<Eigen::MatrixXd> llt(t);
    if (llt.info() != Eigen::Success) return std::nullopt;
    s.aa = llt.solve(Eigen::MatrixXd::Identity(g, g));
  } else {
    s.aa = Eigen::MatrixXd::Zero(0, 0);
  }
  s.ak.resize(m);
  s.kk.resize(m);
  s.next.resize(d_next.size());
  for (size_t k = 0; k < m; ++k) {
    s.ak[k] = -s.aa * x[k].transpose();
    s.kk[k] = d_kk[k] + x[k] * s.aa * x[k].transpose();
    if (k + 1 < m) s.next[k] = d_next[k] + x[k] * s.aa * x[k + 1].transpose();
  }
  return s;
}

}  // namespace org::calib
