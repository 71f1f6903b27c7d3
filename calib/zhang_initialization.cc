#include "calib/zhang_initialization.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "calib/target_view_pose.h"

namespace org::calib {

std::string ZhangMethodToString(ZhangMethod method) {
  switch (method) {
    case ZhangMethod::kFull: return "zhang";
    case ZhangMethod::kCentredPrincipalPoint: return "zhang-centred-principal-point";
    case ZhangMethod::kGuess: return "focal-guess";
  }
  return "unknown";
}

namespace {

// Similarity normalising a point set to centroid 0, mean distance sqrt(2).
Eigen::Matrix3d NormalizingTransform(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  double dist = 0;
  for (const auto& p : pts) dist += (p - mean).norm();
  dist /= static_cast<double>(pts.size());
  const double s = dist > 1e-12 ? std::sqrt(2.0) / dist : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return t;
}

Eigen::Vector2d Apply(const Eigen::Matrix3d& t, const Eigen::Vector2d& p) { return (t * p.homogeneous()).hnormalized(); }

// v_ij of Zhang's paper: h_i^T B h_j = v_ij . b, b = [B11 B12 B22 B13 B23 B33].
Eigen::Matrix<double, 1, 6> Vij(const Eigen::Matrix3d& h, int i, int j) {
  Eigen::Matrix<double, 1, 6> v;
  v << h(0, i) * h(0, j), h(0, i) * h(1, j) + h(1, i) * h(0, j), h(1, i) * h(1, j),
      h(2, i) * h(0, j) + h(0, i) * h(2, j), h(2, i) * h(1, j) + h(1, i) * h(2, j), h(2, i) * h(2, j);
  return v;
}

// Intrinsics from b (normalised pixel frame); nullopt when not definite.
std::optional<Eigen::Matrix3d> KFromB(const Eigen::Matrix<double, 6, 1>& b_in) {
  Eigen::Matrix<double, 6, 1> b = b_in;
  if (b(0) < 0) b = -b;  // B is defined up to scale and sign; B11 > 0
  const double b11 = b(0), b12 = b(1), b22 = b(2), b13 = b(3), b23 = b(4), b33 = b(5);
  const double den = b11 * b22 - b12 * b12;
  if (!(b11 > 0) || !(den > 0)) return std::nullopt;
  const double v0 = (b12 * b13 - b11 * b23) / den;
  const double lambda = b33 - (b13 * b13 + v0 * (b12 * b13 - b11 * b23)) / b11;
  if (!(lambda / b11 > 0)) return std::nullopt;
  const double alpha = std::sqrt(lambda / b11);
  const double beta = std::sqrt(lambda * b11 / den);
  const double u0 = -b13 * alpha * alpha / lambda;  // zero skew
  Eigen::Matrix3d k;
  k << alpha, 0, u0, 0, beta, v0, 0, 0, 1;
  if (!k.allFinite()) return std::nullopt;
  return k;
}

bool Plausible(const Eigen::Matrix3d& k, int width, int height) {
  const double size = std::max(width, height);
  auto ok_f = [&](double f) { return std::isfinite(f) && f > 0.1 * size && f < 20 * size; };
  return ok_f(k(0, 0)) && ok_f(k(1, 1)) && k(0, 2) > 0 && k(0, 2) < width && k(1, 2) > 0 && k(1, 2) < height;
}

std::optional<Eigen::Matrix3d> FullZhang(const std::vector<Eigen::Matrix3d>& hs) {
  if (hs.size() < 3) return std::nullopt;
  Eigen::MatrixXd v(2 * hs.size() + 1, 6);
  for (size_t i = 0; i < hs.size(); ++i) {
    Eigen::Matrix3d h = hs[i] / hs[i].norm();
    v.row(2 * i) = Vij(h, 0, 1);
    v.row(2 * i + 1) = Vij(h, 0, 0) - Vij(h, 1, 1);
  }
  v.row(2 * hs.size()) << 0, 1, 0, 0, 0, 0;  // zero skew
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(v, Eigen::ComputeFullV);
  return KFromB(svd.matrixV().col(5));
}

// Principal point at the origin of the (already centred) pixel frame:
// B = diag(a, b, 1), solve a, b by linear least squares.
std::optional<Eigen::Matrix3d> CentredZhang(const std::vector<Eigen::Matrix3d>& hs) {
  if (hs.empty()) return std::nullopt;
  Eigen::MatrixXd a(2 * hs.size(), 2);
  Eigen::VectorXd rhs(2 * hs.size());
  for (size_t i = 0; i < hs.size(); ++i) {
    const Eigen::Matrix3d h = hs[i] / hs[i].norm();
    a.row(2 * i) << h(0, 0) * h(0, 1), h(1, 0) * h(1, 1);
    rhs(2 * i) = -h(2, 0) * h(2, 1);
    a.row(2 * i + 1) << h(0, 0) * h(0, 0) - h(0, 1) * h(0, 1), h(1, 0) * h(1, 0) - h(1, 1) * h(1, 1);
    rhs(2 * i + 1) = -(h(2, 0) * h(2, 0) - h(2, 1) * h(2, 1));
  }
  Eigen::Vector2d ab = a.colPivHouseholderQr().solve(rhs);
  if (!(ab(0) > 0) || !(ab(1) > 0) || !ab.allFinite()) {
    // One focal length for both axes: a single unknown.
    const Eigen::VectorXd col = a.col(0) + a.col(1);
    const double denom = col.squaredNorm();
    if (!(denom > 0)) return std::nullopt;
    const double s = col.dot(rhs) / denom;
    if (!(s > 0)) return std::nullopt;
    ab = Eigen::Vector2d(s, s);
  }
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = 1.0 / std::sqrt(ab(0));
  k(1, 1) = 1.0 / std::sqrt(ab(1));
  if (!k.allFinite()) return std::nullopt;
  return k;
}

std::optional<Rigid3> PoseFromHomography(const Eigen::Matrix3d& k, const Eigen::Matrix3d& h) {
  const Eigen::Matrix3d m = k.inverse() * h;
  const double n1 = m.col(0).norm();
  if (!(n1 > 0)) return std::nullopt;
  double lambda = 1.0 / n1;
  if (m(2, 2) * lambda < 0) lambda = -lambda;  // target in front of the camera
  Eigen::Matrix3d r;
  r.col(0) = lambda * m.col(0);
  r.col(1) = lambda * m.col(1);
  r.col(2) = r.col(0).cross(r.col(1));
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) return std::nullopt;
  const Eigen::Vector3d t = lambda * m.col(2);
  if (!r.allFinite() || !t.allFinite()) return std::nullopt;
  return Rigid3(r, t);
}

}  // namespace

std::optional<Eigen::Matrix3d> TargetHomography(const TargetView& view) {
  if (view.corners.size() < 4) return std::nullopt;
  std::vector<Eigen::Vector2d> src, dst;
  for (const CornerObservation& c : view.corners) {
    src.emplace_back(c.p_in_target.x(), c.p_in_target.y());
    dst.push_back(c.pixel);
  }
  const Eigen::Matrix3d ts = NormalizingTransform(src), td = NormalizingTransform(dst);
  Eigen::MatrixXd a(2 * src.size(), 9);
  for (size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector2d s = Apply(ts, src[i]), d = Apply(td, dst[i]);
    a.row(2 * i) << s.x(), s.y(), 1, 0, 0, 0, -d.x() * s.x(), -d.x() * s.y(), -d.x();
    a.row(2 * i + 1) << 0, 0, 0, s.x(), s.y(), 1, -d.y() * s.x(), -d.y() * s.y(), -d.y();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  // Rank < 8: points (nearly) collinear.
  if (!(sv(7) > 1e-9 * sv(0))) return std::nullopt;
  Eigen::Matrix3d hn;
  const Eigen::VectorXd x = svd.matrixV().col(8);
  hn << x(0), x(1), x(2), x(3), x(4), x(5), x(6), x(7), x(8);
  const Eigen::Matrix3d h = td.inverse() * hn * ts;
  if (!h.allFinite() || std::abs(h(2, 2)) < 1e-300) return std::nullopt;
  return h / h(2, 2);
}

ZhangInitialization InitializeIntrinsicsZhang(const std::vector<TargetView>& views, int width, int height,
                                              CameraModelType type, int num_distortion) {
  ZhangInitialization out;
  // Pixel normalisation: centre of the image at 0, scale 1 / max(w, h).
  const double scale = 1.0 / std::max(1, std::max(width, height));
  const double cx0 = 0.5 * (width - 1), cy0 = 0.5 * (height - 1);
  Eigen::Matrix3d n;
  n << scale, 0, -scale * cx0, 0, scale, -scale * cy0, 0, 0, 1;

  std::vector<std::optional<Eigen::Matrix3d>> homographies;
  std::vector<Eigen::Matrix3d> normalized;
  for (const TargetView& v : views) {
    homographies.push_back(TargetHomography(v));
    if (homographies.back()) normalized.push_back(n * *homographies.back());
  }
  Eigen::Matrix3d k;
  bool have = false;
  if (auto kn = FullZhang(normalized)) {
    k = n.inverse() * *kn;
    if (Plausible(k, width, height)) {
      have = true;
      out.method = ZhangMethod::kFull;
    }
  }
  if (!have) {
    if (normalized.size() < 3) {
      out.warnings.push_back("closed-form initialisation: fewer than 3 usable views; principal point fixed at the centre");
    } else {
      out.warnings.push_back(
          "closed-form initialisation: Zhang's solution is degenerate (views too similar or without tilt); "
          "principal point fixed at the centre");
    }
    if (auto kn = CentredZhang(normalized)) {
      k = n.inverse() * *kn;
      if (Plausible(k, width, height)) {
        have = true;
        out.method = ZhangMethod::kCentredPrincipalPoint;
      }
    }
  }
  if (!have) {
    out.warnings.push_back("closed-form initialisation failed; starting from fx = fy = max(width, height) = " +
                           std::to_string(std::max(width, height)) + " px");
    k << std::max(width, height), 0, cx0, 0, std::max(width, height), cy0, 0, 0, 1;
    out.method = ZhangMethod::kGuess;
  }
  out.camera.type = type;
  out.camera.width = width;
  out.camera.height = height;
  out.camera.fx = k(0, 0);
  out.camera.fy = k(1, 1);
  out.camera.cx = k(0, 2);
  out.camera.cy = k(1, 2);
  out.camera.distortion.assign(num_distortion, 0.0);

  for (size_t i = 0; i < views.size(); ++i) {
    std::optional<Rigid3> guess;
    if (homographies[i]) guess = PoseFromHomography(k, *homographies[i]);
    std::optional<Rigid3> pose = EstimateCameraFromTarget(out.camera, views[i], guess);
    if (!pose) pose = guess;
    out.camera_from_target.push_back(pose);
  }
  return out;
}

}  // namespace org::calib
