#include "calib/planar_hand_eye.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "calib/robust_scale.h"
#include "calib/wheel_odometry.h"
#include "core/error.h"
#include "core/fixed_format.h"

namespace org::calib {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;

Eigen::Matrix3d NominalRotation() {
  Eigen::Matrix3d r;
  // Columns: the camera's x, y, z axes in the base frame.
  r << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return r;
}

Eigen::Vector3d RotationVector(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q);
  return aa.angle() * aa.axis();
}

// The odometry motion of a pair as used by the solver: rotation angle and
// xy translation; from the wheel model when wheels are estimated.
struct PairMotion {
  double theta = 0;
  Eigen::Vector2d t_a = Eigen::Vector2d::Zero();  // xy translation (wheels: for b = 1)
  Eigen::Vector3d t_b_level = Eigen::Vector3d::Zero();  // R_0 t_B
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();    // rotation vector of B
};

Eigen::Matrix2d Rot2(double a) {
  Eigen::Matrix2d r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

// Reduced quadratic of step 2 for the given pairs: cost(yaw) = h^T Q h, h = (c, s, 1).
// `with_b` adds b as a linear unknown (wheel case: t_A = b m).
struct YawProblem {
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  Eigen::MatrixXd Mw, A;  // for recovering the linear unknowns
  bool with_b = false;

  double Cost(double yaw) const {
    const Eigen::Vector3d h(std::cos(yaw), std::sin(yaw), with_b ? 0.0 : 1.0);
    return h.dot(Q * h);
  }
  Eigen::VectorXd Linear(double yaw) const {
    const Eigen::Vector3d h(std::cos(yaw), std::sin(yaw), with_b ? 0.0 : 1.0);
    const Eigen::VectorXd rhs = -(A * h);
    return Mw.colPivHouseholderQr().solve(rhs);
  }
};

YawProblem BuildYawProblem(const std::vector<PairMotion>& motions, const std::vector<bool>& use, bool with_b) {
  int rows = 0;
  for (size_t k = 0; k < motions.size(); ++k) rows += use[k] ? 2 : 0;
  const int nw = with_b ? 3 : 2;
  YawProblem p;
  p.with_b = with_b;
  p.Mw = Eigen::MatrixXd::Zero(rows, nw);
  p.A = Eigen::MatrixXd::Zero(rows, 3);
  int r = 0;
  for (size_t k = 0; k < motions.size(); ++k) {
    if (!use[k]) continue;
    const PairMotion& m = motions[k];
    p.Mw.block<2, 2>(r, 0) = Rot2(m.theta) - Eigen::Matrix2d::Identity();
    const double bx = m.t_b_level.x(), by = m.t_b_level.y();
    // -Rz(yaw) tb = -[bx -by; by bx] (c, s)
    p.A(r, 0) = -bx;
    p.A(r, 1) = by;
    p.A(r + 1, 0) = -by;
    p.A(r + 1, 1) = -bx;
    if (with_b) {
      p.Mw.block<2, 1>(r, 2) = m.t_a;
    } else {
      p.A.block<2, 1>(r, 2) = m.t_a;
    }
    r += 2;
  }
  const Eigen::MatrixXd MtM = p.Mw.transpose() * p.Mw;
  const Eigen::MatrixXd MtA = p.Mw.transpose() * p.A;
  p.Q = p.A.transpose() * p.A - MtA.transpose() * MtM.ldlt().solve(MtA);
  return p;
}

// Minimises cost on the circle; returns the yaw and the cost range (for observability).
double MinimiseYaw(const YawProblem& p, double* cost_min, double* cost_max) {
  const int kSamples = 720;
  double best_yaw = 0, best = 1e300, worst = -1e300;
  for (int i = 0; i < kSamples; ++i) {
    const double yaw = -M_PI + 2 * M_PI * i / kSamples;
    const double c = p.Cost(yaw);
    if (c < best) {
      best = c;
      best_yaw = yaw;
    }
    worst = std::max(worst, c);
  }
  double lo = best_yaw - 2 * M_PI / kSamples, hi = best_yaw + 2 * M_PI / kSamples;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 80; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (p.Cost(a) < p.Cost(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  const double yaw = (lo + hi) / 2;
  *cost_min = p.Cost(yaw);
  *cost_max = worst;
  return yaw;
}

}  // namespace

Eigen::Matrix3d BaseFromCameraRotation(const MountAngles& a) {
  const Eigen::Matrix3d m = (Eigen::AngleAxisd(a.yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return m * NominalRotation();
}

MountAngles MountAnglesOf(const Eigen::Matrix3d& r) {
  const Eigen::Matrix3d m = r * NominalRotation().transpose();
  MountAngles a;
  a.yaw = std::atan2(m(1, 0), m(0, 0));
  a.pitch = -std::asin(std::clamp(m(2, 0), -1.0, 1.0));
  a.roll = std::atan2(m(2, 1), m(2, 2));
  return a;
}

bool PlanarHandEyeOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (trim_iterations < 0) return fail("trim_iterations must be >= 0");
  if (!(trim_k > 1)) return fail("trim_k must be > 1");
  if (!(min_axis_rotation_deg > 0)) return fail("min_axis_rotation_deg must be > 0");
  if (min_turning_pairs < 2) return fail("min_turning_pairs must be >= 2");
  if (!(min_total_rotation_deg >= 0)) return fail("min_total_rotation_deg must be >= 0");
  return true;
}

PlanarHandEyeResult SolvePlanarHandEye(const std::vector<MotionPair>& pairs, double camera_height,
                                       const PlanarHandEyeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("planar hand-eye: " + why);
  PlanarHandEyeResult result;
  const size_t n = pairs.size();
  if (n < 3) throw Error("odom-camera: only " + std::to_string(n) + " usable motion pairs; need a longer drive with turns in view of the target");
  const double min_axis = options.min_axis_rotation_deg * kDegToRad;

  bool wheels = options.estimate_wheels;
  for (const MotionPair& p : pairs) wheels = wheels && !p.wheel_steps.empty();

  std::vector<PairMotion> motions(n);
  for (size_t k = 0; k < n; ++k) {
    motions[k].omega_b = RotationVector(pairs[k].cam_i_from_cam_j.rotation);
    motions[k].theta = pairs[k].odom_rotation_rad;
    motions[k].t_a = pairs[k].base_i_from_base_j.translation.head<2>();
  }
  std::vector<bool> use(n, true);

  // Motion content checks (before any solve).
  int turning = 0, positive = 0, negative = 0;
  double total_rotation = 0;
  for (const MotionPair& p : pairs) {
    if (std::abs(p.odom_rotation_rad) >= min_axis) {
      ++turning;
      (p.odom_rotation_rad > 0 ? positive : negative)++;
    }
    total_rotation += std::abs(p.odom_rotation_rad);
  }
  if (turning < options.min_turning_pairs) {
    throw Error("odom-camera: the drive is (nearly) a straight line: only " + std::to_string(turning) +
                " motion pairs turn by >= " + FormatFixed(options.min_axis_rotation_deg, 1) + " deg (need " +
                std::to_string(options.min_turning_pairs) +
                "); roll, pitch and the camera's x, y are not observable without turns");
  }
  if (positive == 0 || negative == 0) {
    result.warnings.push_back("the robot turned one way only (" + std::string(positive ? "left" : "right") +
                              "); turning both ways makes the solution better conditioned");
  }
  if (total_rotation * kRadToDeg < options.min_total_rotation_deg) {
    result.warnings.push_back("little rotation: the motion pairs turn " + FormatFixed(total_rotation * kRadToDeg, 1) +
                              " deg in all (want >= " + FormatFixed(options.min_total_rotation_deg, 0) + ")");
  }

  Eigen::Vector3d u(0, -1, 0);
  double J21 = 0, J22 = 0;
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  double yaw = 0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double b = 0;
  std::vector<double> axis_res(n, 0), trans_res(n, 0);
  for (int round = 0; round <= options.trim_iterations; ++round) {
    // 1. Rotation axis.
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    Eigen::Vector3d signed_sum = Eigen::Vector3d::Zero();
    int votes = 0;
    for (size_t k = 0; k < n; ++k) {
      if (!use[k] || std::abs(motions[k].theta) < min_axis) continue;
      S += motions[k].omega_b * motions[k].omega_b.transpose();
      signed_sum += (motions[k].theta > 0 ? 1.0 : -1.0) * motions[k].omega_b;
      ++votes;
    }
    if (votes < options.min_turning_pairs) {
      throw Error("odom-camera: too few consistent turning motion pairs (" + std::to_string(votes) + ") after trimming outliers");
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
    u = eig.eigenvectors().col(2);
    if (u.dot(signed_sum) < 0) u = -u;
    R0 = Eigen::Quaterniond::FromTwoVectors(u, Eigen::Vector3d::UnitZ()).toRotationMatrix();

    // 3a. Wheel Jacobian from the camera's rotation angles.
    if (wheels) {
      Eigen::MatrixXd L(n, 2);
      Eigen::VectorXd th(n);
      int r = 0;
      for (size_t k = 0; k < n; ++k) {
        if (!use[k]) continue;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        for (const Eigen::Vector2d& s : pairs[k].wheel_steps) sum += s;
        L.row(r) = sum.transpose();
        th(r) = u.dot(motions[k].omega_b);
        ++r;
      }
      const Eigen::Vector2d J = L.topRows(r).colPivHouseholderQr().solve(th.head(r));
      J21 = J.x();
      J22 = J.y();
      for (size_t k = 0; k < n; ++k) {
        double x, y, t;
        IntegrateDiffDrive(-J21, J22, 1.0, pairs[k].wheel_steps, &x, &y, &t);
        motions[k].theta = t;
        motions[k].t_a = Eigen::Vector2d(x, y);
      }
    }
    for (size_t k = 0; k < n; ++k) motions[k].t_b_level = R0 * pairs[k].cam_i_from_cam_j.translation;

    // 2. Yaw, x, y (and b).
    const YawProblem problem = BuildYawProblem(motions, use, wheels);
    double cmin = 0, cmax = 0;
    yaw = MinimiseYaw(problem, &cmin, &cmax);
    if (!(cmax > 0) || (cmax - cmin) < 0.05 * cmax) {
      throw Error("odom-camera: the camera's yaw is not observable: the drive has (nearly) no translation "
                  "(in-place turns only); drive forward and back as well");
    }
    Eigen::VectorXd w = problem.Linear(yaw);
    if (wheels && w(2) < 0) {  // yaw + pi with b < 0 fits equally: take b > 0
      yaw = yaw > 0 ? yaw - M_PI : yaw + M_PI;
      w = problem.Linear(yaw);
    }
    xy = w.head<2>();
    b = wheels ? w(2) : 0.0;

    // Residuals and trimming.
    const Eigen::Matrix2d Ry = Rot2(yaw);
    std::vector<double> axis_in, trans_in;
    for (size_t k = 0; k < n; ++k) {
      const PairMotion& m = motions[k];
      const Eigen::Vector2d ta = wheels ? Eigen::Vector2d(b * m.t_a) : m.t_a;
      trans_res[k] = ((Rot2(m.theta) - Eigen::Matrix2d::Identity()) * xy + ta - Ry * m.t_b_level.head<2>()).norm();
      const double angle = m.omega_b.norm();
      axis_res[k] = angle < min_axis ? 0.0
                                     : std::acos(std::clamp(m.omega_b.dot((m.theta > 0 ? 1.0 : -1.0) * u) / angle, -1.0, 1.0));
      if (!use[k]) continue;
      trans_in.push_back(trans_res[k]);
      if (angle >= min_axis) axis_in.push_back(axis_res[k]);
    }
    if (round == options.trim_iterations) break;
    const double s_axis = std::max(RobustScale(axis_in), 1e-5);
    const double s_trans = std::max(RobustScale(trans_in), 1e-5);
    bool changed = false;
    for (size_t k = 0; k < n; ++k) {
      const bool keep = axis_res[k] <= options.trim_k * s_axis && trans_res[k] <= options.trim_k * s_trans;
      if (keep != use[k]) changed = true;
      use[k] = keep;
    }
    if (!changed) break;
  }

  result.inlier = use;
  result.num_inliers = static_cast<int>(std::count(use.begin(), use.end(), true));
  double sa = 0, st = 0;
  int na = 0;
  for (size_t k = 0; k < n; ++k) {
    if (!use[k]) continue;
    st += trans_res[k] * trans_res[k];
    if (axis_res[k] > 0) {
      sa += axis_res[k] * axis_res[k];
      ++na;
    }
  }
  result.rms_axis_deg = std::sqrt(sa / std::max(1, na)) * kRadToDeg;
  result.rms_translation_m = std::sqrt(st / std::max(1, result.num_inliers));
  result.up_in_camera = u;
  const Eigen::Matrix3d R_X = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R0;
  result.base_from_camera = Rigid3(R_X, Eigen::Vector3d(xy.x(), xy.y(), camera_height));
  if (wheels) {
    WheelOdometryParams w;
    w.wheel_base = b;
    w.wheel_radius_left = -J21 * b;
    w.wheel_radius_right = J22 * b;
    if (!(w.wheel_base > 0) || !(w.wheel_radius_left > 0) || !(w.wheel_radius_right > 0)) {
      result.warnings.push_back("wheel parameters came out non-positive (rl " + FormatFixed(w.wheel_radius_left, 4) + ", rr " +
                                FormatFixed(w.wheel_radius_right, 4) + ", b " + FormatFixed(w.wheel_base, 4) +
                                "); not estimated: check the wheel-angle file's signs");
    } else {
      result.wheels = w;
    }
  }
  return result;
}

}  // namespace org::calib
