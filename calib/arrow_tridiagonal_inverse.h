#pragma once

// Selected blocks of the inverse of a symmetric positive definite matrix
// with block-arrow-tridiagonal structure,
//
//       [ A    C_1  C_2  ...  C_m ]      A:   g x g (global parameters)
//   N = [ C_1' D_1  U_1           ]      C_k: g x 3
//       [ C_2' U_1' D_2  U_2      ]      D_k, U_k: 3 x 3 (per-frame poses,
//       [ ...            ...      ]      coupled to the next one only)
//
// the normal matrix J'J of a calibration whose per-frame parameters are
// linked to their neighbours (odometry) and to a few globals (extrinsic,
// target pose, wheels). Returns S = N^-1 on the blocks a residual of such a
// problem touches: S_AA, S_{A,k}, S_{k,k}, S_{k,k+1}, in O(m g^2) instead of
// the O((g + 3m)^3) of a dense inverse.
//
// Math: with the block-tridiagonal D, its forward pivots Delta_1 = D_1,
// Delta_k = D_k - U_{k-1}' Delta_{k-1}^-1 U_{k-1} and backward pivots
// Gamma_m = D_m, Gamma_k = D_k - U_k Gamma_{k+1}^-1 U_k', the blocks of
// D^-1 are (D^-1)_kk = (D_k - U_{k-1}' Delta_{k-1}^-1 U_{k-1}
// - U_k Gamma_{k+1}^-1 U_k')^-1 and (D^-1)_{k,k+1} = -Delta_k^-1 U_k
// (D^-1)_{k+1,k+1}. With X = D^-1 C' (block-tridiagonal solves) and the
// Schur complement T = A - C X: S_AA = T^-1, S_{A,k} = -S_AA X_k',
// S_{k,l} = (D^-1)_{k,l} + X_k S_AA X_l'.

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace org::calib {

struct ArrowTridiagonal {
  Eigen::MatrixXd a;                                      // g x g
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3>> c;  // m blocks, g x 3
  std::vector<Eigen::Matrix3d> d;                         // m diagonal blocks
  std::vector<Eigen::Matrix3d> u;                         // m - 1 blocks D_{k,k+1}
  // Zero blocks for g globals and m frames.
  static ArrowTridiagonal Zero(int g, int m);
};

struct ArrowTridiagonalInverse {
  Eigen::MatrixXd aa;                                     // S_AA
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3>> ak; // S_{A,k}
  std::vector<Eigen::Matrix3d> kk;                        // S_{k,k}
  std::vector<Eigen::Matrix3d> next;                      // S_{k,k+1}
};

// nullopt when N is not positive definite (a pivot is singular).
std::optional<ArrowTridiagonalInverse> InvertArrowTridiagonal(const ArrowTridiagonal& n);

}  // namespace org::calib
