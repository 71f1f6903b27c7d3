#include "calib/bundle_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/fixed_format.h"
#include "core/ground_homography.h"
#include "core/progress.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

// The inlier floor tracks of one usable pair, for the diagnosis.
struct PairTracks {
  Rigid3 odom_from_base_t, odom_from_base_s;
  std::vector<Eigen::Vector2d> in_t, in_s;
};

Eigen::Matrix3d PairHomography(const CalibrationBundle& b, const PairTracks& p) {
  return GroundHomographyFromOdometry(b.camera.K(), p.odom_from_base_t, p.odom_from_base_s, b.base_from_camera, b.ground);
}

// Median over every inlier track of | H x_t - x_s |: the bundle's error on
// the floor, robust to the few reflection tracks that pass for floor.
double MedianError(const CalibrationBundle& b, const std::vector<PairTracks>& pairs) {
  std::vector<double> errors;
  for (const PairTracks& p : pairs) {
    const Eigen::Matrix3d h = PairHomography(b, p);
    for (size_t i = 0; i < p.in_t.size(); ++i) errors.push_back((ApplyHomography(h, p.in_t[i]) - p.in_s[i]).norm());
  }
  if (errors.empty()) return 0.0;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}

// Robust cost of a bundle's prediction over the inlier tracks (Cauchy,
// scale 1 px), so that a few tracks of reflections near the floor do not
// pull the fit.
double RobustCost(const CalibrationBundle& b, const std::vector<PairTracks>& pairs) {
  double sum = 0;
  for (const PairTracks& p : pairs) {
    const Eigen::Matrix3d h = PairHomography(b, p);
    for (size_t i = 0; i < p.in_t.size(); ++i) sum += std::log1p((ApplyHomography(h, p.in_t[i]) - p.in_s[i]).squaredNorm());
  }
  return sum;
}

// The change of `parameter` that minimises the robust cost: a scan over its
// range, then golden-section search around the best sample.
ParameterExplanation FitParameter(const CalibrationBundle& bundle, const std::vector<PairTracks>& pairs,
                                  BundleParameter parameter) {
  const double range = IsAngle(parameter) ? 6.0 * kDeg
                       : parameter == BundleParameter::kHeight ? 0.4 * bundle.ground.distance
                                                               : 0.3;
  auto cost = [&](double delta) { return RobustCost(PerturbBundle(bundle, parameter, delta), pairs); };
  const int steps = 120;
  int best = steps / 2;
  double best_cost = cost(0.0);
  for (int i = 0; i <= steps; ++i) {
    const double c = cost(-range + 2.0 * range * i / steps);
    if (c < best_cost) {
      best_cost = c;
      best = i;
    }
  }
  const double step = 2.0 * range / steps;
  double lo = -range + step * (best - 1), hi = -range + step * (best + 1);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double c1 = cost(x1), c2 = cost(x2);
  for (int it = 0; it < 40; ++it) {
    if (c1 < c2) {
      hi = x2;
      x2 = x1;
      c2 = c1;
      x1 = hi - g * (hi - lo);
      c1 = cost(x1);
    } else {
      lo = x1;
      x1 = x2;
      c1 = c2;
      x2 = lo + g * (hi - lo);
      c2 = cost(x2);
    }
  }
  ParameterExplanation e;
  e.parameter = parameter;
  e.change = 0.5 * (lo + hi);
  e.cost = cost(e.change);
  e.residual_px = MedianError(PerturbBundle(bundle, parameter, e.change), pairs);
  return e;
}

// Frame pairs (t, s): for each t the latest s the base moved far enough
// from, then at most max_pairs of them spread over the sequence.
std::vector<std::pair<size_t, size_t>> SelectPairs(const Sequence& seq, const CalibCheckOptions& o) {
  std::vector<std::pair<size_t, size_t>> all;
  for (size_t t = 1; t < seq.size(); ++t) {
    const Rigid3& pose_t = seq.frames()[t].odometry.odom_from_base;
    for (size_t k = 1; k <= static_cast<size_t>(o.max_gap) && k <= t; ++k) {
      const Rigid3 rel = seq.frames()[t - k].odometry.odom_from_base.Inverse() * pose_t;
      if (rel.translation.norm() >= o.min_translation_m) {
        all.emplace_back(t, t - k);
        break;
      }
    }
  }
  if (static_cast<int>(all.size()) <= o.max_pairs) return all;
  std::vector<std::pair<size_t, size_t>> picked;
  for (int i = 0; i < o.max_pairs; ++i) {
    picked.push_back(all[(all.size() - 1) * i / std::max(1, o.max_pairs - 1)]);
  }
  picked.erase(std::unique(picked.begin(), picked.end()), picked.end());
  return picked;
}

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat g;
  if (bgr.channels() == 1) return bgr;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

// Frame s warped into t by the bundle's H, frame t, and their difference on
// the floor, side by side with a caption.
cv::Mat DrawCheckPicture(const cv::Mat& warped_s, const cv::Mat& image_t, const cv::Mat& floor_t,
                         const std::string& caption) {
  cv::Mat floor3;
  cv::cvtColor(floor_t, floor3, cv::COLOR_GRAY2BGR);
  cv::Mat dimmed_w = warped_s.clone(), dimmed_t = image_t.clone();
  dimmed_w.setTo(cv::Scalar::all(0), floor_t == 0);
  cv::Mat diff;
  cv::absdiff(warped_s, image_t, diff);
  diff.convertTo(diff, CV_8U, 3.0);
  diff.setTo(cv::Scalar::all(0), floor_t == 0);
  cv::Mat row;
  cv::hconcat(std::vector<cv::Mat>{dimmed_w, dimmed_t, diff}, row);
  const double scale = row.cols > 1920 ? 1920.0 / row.cols : 1.0;
  if (scale < 1.0) cv::resize(row, row, cv::Size(), scale, scale, cv::INTER_AREA);
  const int band = 22;
  cv::Mat out(row.rows + 2 * band, row.cols, CV_8UC3, cv::Scalar::all(0));
  row.copyTo(out.rowRange(band, band + row.rows));
  cv::putText(out, caption, cv::Point(4, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  const int w = row.cols / 3;
  const char* names[3] = {"frame t-k warped by the bundle's floor homography", "frame t", "|difference| x3 on the floor"};
  for (int i = 0; i < 3; ++i) {
    cv::putText(out, names[i], cv::Point(i * w + 4, band + row.rows + 16), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  }
  return out;
}

struct CheckedPair {
  FloorPairCheck check;
  PairTracks tracks;
  cv::Mat warped_s, image_t, floor_t;
};

CheckedPair CheckOnePair(const Sequence& seq, size_t t, size_t s, const CalibrationBundle& bundle,
                         const cv::Mat& undistorted_grid, const cv::Mat& horizon_mask, const CalibCheckOptions& o) {
  CheckedPair out;
  FloorPairCheck& c = out.check;
  c.t = t;
  c.s = s;
  out.tracks.odom_from_base_t = seq.frames()[t].odometry.odom_from_base;
  out.tracks.odom_from_base_s = seq.frames()[s].odometry.odom_from_base;
  const Eigen::Matrix3d h = PairHomography(bundle, out.tracks);
  out.image_t = seq.ReadImage(t);
  const cv::Mat image_s = seq.ReadImage(s);
  const std::optional<cv::Mat> labels = seq.ReadLabel(t);
  out.floor_t = labels ? FloorMask(bundle.camera, bundle.ground, *labels, o.tracking) : horizon_mask;
  const WarpedFrame warped = WarpByHomography(image_s, bundle.camera, undistorted_grid, h);
  out.warped_s = warped.image;
  const FloorTracks tracks = TrackFloor(Gray(out.image_t), WarpedFrame{Gray(warped.image), warped.valid}, out.floor_t,
                                        bundle.camera, h, o.tracking);
  c.corners = tracks.corners;
  c.tracks = static_cast<int>(tracks.in_t.size());
  if (c.tracks < o.min_inliers) {
    c.why_not = "too little floor texture: " + std::to_string(c.corners) + " textured floor corners, " +
                std::to_string(c.tracks) + " tracked (need " + std::to_string(o.min_inliers) + ")";
    return out;
  }
  // Planes among the tracks, largest first (sequential RANSAC); the floor is
  // the one that moves most nearly as the bundle predicts. The mirror images
  // of walls are planes too, but virtual ones below the floor, whose
  // parallax against the floor is of the order of the floor's own motion.
  std::vector<size_t> remaining(tracks.in_t.size());
  for (size_t i = 0; i < remaining.size(); ++i) remaining[i] = i;
  Eigen::Matrix3d h_obs = Eigen::Matrix3d::Identity();
  std::vector<size_t> floor_tracks;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int plane = 0; plane < o.max_planes && static_cast<int>(remaining.size()) >= o.min_inliers; ++plane) {
    std::vector<cv::Point2f> a, b;
    for (size_t i : remaining) {
      a.emplace_back(static_cast<float>(tracks.in_t[i].x()), static_cast<float>(tracks.in_t[i].y()));
      b.emplace_back(static_cast<float>(tracks.in_s[i].x()), static_cast<float>(tracks.in_s[i].y()));
    }
    std::vector<uchar> inlier;
    const cv::Mat hcv = cv::findHomography(a, b, cv::RANSAC, o.ransac_threshold_px, inlier, 2000, 0.999);
    if (hcv.empty()) break;
    Eigen::Matrix3d hc;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) hc(r, k) = hcv.at<double>(r, k);
    }
    std::vector<size_t> members, rest;
    std::vector<double> distances;
    for (size_t j = 0; j < remaining.size(); ++j) {
      if (inlier[j]) {
        members.push_back(remaining[j]);
        distances.push_back((ApplyHomography(hc, tracks.in_t[remaining[j]]) -
                             ApplyHomography(h, tracks.in_t[remaining[j]])).norm());
      } else {
        rest.push_back(remaining[j]);
      }
    }
    if (static_cast<int>(members.size()) < o.min_inliers) break;
    std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
    const double distance = distances[distances.size() / 2];
    ++c.planes;
    if (distance < best_distance) {
      best_distance = distance;
      h_obs = hc;
      floor_tracks = members;
    }
    remaining = rest;
  }
  if (floor_tracks.empty()) {
    c.why_not = "only " + std::to_string(c.tracks) + " floor tracks and no plane of " + std::to_string(o.min_inliers) +
                " among them";
    return out;
  }
  std::vector<cv::Point2f> hull_in;
  double fit = 0;
  for (size_t i : floor_tracks) {
    out.tracks.in_t.push_back(tracks.in_t[i]);
    out.tracks.in_s.push_back(tracks.in_s[i]);
    hull_in.emplace_back(static_cast<float>(tracks.in_t[i].x()), static_cast<float>(tracks.in_t[i].y()));
    fit += (ApplyHomography(h_obs, tracks.in_t[i]) - tracks.in_s[i]).squaredNorm();
  }
  c.inliers = static_cast<int>(out.tracks.in_t.size());
  if (c.inliers > 0) {
    c.fit_px = std::sqrt(fit / c.inliers);
    c.residual_px = MedianError(bundle, {out.tracks});
  }
  std::vector<cv::Point2f> hull;
  if (hull_in.size() >= 3) cv::convexHull(hull_in, hull);
  c.spread_fraction = hull.size() >= 3 ? cv::contourArea(hull) / (double(bundle.camera.width) * bundle.camera.height) : 0.0;
  if (c.inliers < o.min_inliers) {
    c.why_not = "only " + std::to_string(c.inliers) + " floor tracks move as one plane (need " +
                std::to_string(o.min_inliers) + ")";
  } else if (c.spread_fraction < o.min_spread_fraction) {
    c.why_not = "the floor tracks cover only " + FormatFixed(100 * c.spread_fraction, 1) + " % of the image (need " +
                FormatFixed(100 * o.min_spread_fraction, 1) + " %)";
  } else {
    c.usable = true;
  }
  return out;
}

std::string ExplanationText(const ParameterExplanation& e) {
  // The bundle is off by -change; correcting it means adding `change`.
  return BundleParameterName(e.parameter) + " " + FormatParameterChange(e.parameter, e.change) + " (then " +
         FormatFixed(e.residual_px, 2) + " px)";
}

SequenceCheck CheckSequence(const Sequence& seq, const CalibrationBundle& bundle, const cv::Mat& undistorted_grid,
                            const cv::Mat& horizon_mask, const CalibCheckOptions& o, const fs::path& report_dir,
                            std::vector<fs::path>* written) {
  SequenceCheck sc;
  sc.id = seq.id();
  const auto pairs = SelectPairs(seq, o);
  if (pairs.empty()) {
    sc.reason = "the base never moved " + FormatFixed(o.min_translation_m, 2) + " m within " + std::to_string(o.max_gap) +
                " frames (turns in place alone cannot tell the floor from its reflections)";
    return sc;
  }
  std::vector<CheckedPair> checked;
  std::vector<PairTracks> usable;
  for (const auto& [t, s] : pairs) {
    CheckedPair cp = CheckOnePair(seq, t, s, bundle, undistorted_grid, horizon_mask, o);
    sc.pairs.push_back(cp.check);
    if (cp.check.usable) {
      usable.push_back(cp.tracks);
      checked.push_back(std::move(cp));
    }
  }
  if (static_cast<int>(usable.size()) < o.min_pairs) {
    std::map<std::string, int> reasons;
    for (const FloorPairCheck& p : sc.pairs) {
      if (!p.usable) ++reasons[p.why_not.substr(0, p.why_not.find(':'))];
    }
    std::string common;
    int most = 0;
    for (const auto& [r, n] : reasons) {
      if (n > most) {
        most = n;
        common = r;
      }
    }
    int max_tracks = 0;
    for (const FloorPairCheck& p : sc.pairs) max_tracks = std::max(max_tracks, p.inliers > 0 ? p.inliers : p.tracks);
    sc.reason = std::to_string(usable.size()) + " of " + std::to_string(sc.pairs.size()) + " frame pairs usable (need " +
                std::to_string(o.min_pairs) + "): " + common + " (at most " + std::to_string(max_tracks) +
                " floor tracks in a pair)";
    return sc;
  }
  double fit = 0;
  for (const CheckedPair& cp : checked) {
    sc.inliers += cp.check.inliers;
    fit += cp.check.fit_px * cp.check.fit_px * cp.check.inliers;
  }
  sc.fit_px = std::sqrt(fit / std::max(1, sc.inliers));
  sc.residual_px = MedianError(bundle, usable);
  sc.verdict = sc.residual_px <= o.max_residual_px ? CheckVerdict::kPass : CheckVerdict::kFail;
  if (sc.verdict == CheckVerdict::kFail) {
    for (BundleParameter p : AllBundleParameters()) sc.explanations.push_back(FitParameter(bundle, usable, p));
    std::sort(sc.explanations.begin(), sc.explanations.end(),
              [](const ParameterExplanation& a, const ParameterExplanation& b) { return a.cost < b.cost; });
  }
  if (o.pictures) {
    std::vector<size_t> order(checked.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return checked[a].check.residual_px < checked[b].check.residual_px; });
    const CheckedPair& cp = checked[order[order.size() / 2]];
    const std::string caption = sc.id.ToString() + "  frames " + std::to_string(cp.check.t + 1) + " <- " +
                                std::to_string(cp.check.s + 1) + "  residual " + FormatFixed(cp.check.residual_px, 2) +
                                " px  " + CheckVerdictToString(sc.verdict);
    sc.picture = report_dir / (sc.id.split + "_" + sc.id.scene + "_" + sc.id.seq + ".png");
    WriteImageAtomic(sc.picture, DrawCheckPicture(cp.warped_s, cp.image_t, cp.floor_t, caption));
    written->push_back(sc.picture);
  }
  return sc;
}

std::string Summary(const CalibCheckOptions& o, const fs::path& calibration, const CalibCheckResult& r) {
  std::ostringstream s;
  s << "calib check: " << calibration.string() << " against " << r.sequences.size() << " sequence(s) of "
    << o.root.string() << " (pass: residual <= " << FormatFixed(o.max_residual_px, 2) << " px)\n";
  for (const SequenceCheck& q : r.sequences) {
    int usable = 0;
    for (const FloorPairCheck& p : q.pairs) usable += p.usable ? 1 : 0;
    s << "  " << q.id.ToString() << ": " << CheckVerdictToString(q.verdict);
    if (q.verdict == CheckVerdict::kUndecidable) {
      s << " - " << q.reason << "\n";
      continue;
    }
    s << ", residual " << FormatFixed(q.residual_px, 2) << " px (tracking noise " << FormatFixed(q.fit_px, 2) << " px; "
      << usable << " of " << q.pairs.size() << " frame pairs, " << q.inliers << " floor tracks)\n";
    if (!q.explanations.empty()) {
      s << "    likeliest single change of the bundle: " << ExplanationText(q.explanations[0]) << "\n";
      s << "    then:";
      for (size_t i = 1; i < q.explanations.size() && i < 3; ++i) s << (i > 1 ? ";" : "") << " " << ExplanationText(q.explanations[i]);
      s << "\n";
    }
  }
  s << "  " << r.passed << " pass, " << r.failed << " fail, " << r.undecidable << " undecidable\n";
  if (r.passed + r.failed == 0) s << "  nothing could be checked: no sequence shows enough floor texture and motion\n";
  return s.str();
}

}  // namespace

std::string CheckVerdictToString(CheckVerdict verdict) {
  switch (verdict) {
    case CheckVerdict::kPass: return "pass";
    case CheckVerdict::kFail: return "FAIL";
    case CheckVerdict::kUndecidable: return "undecidable";
  }
  return "?";
}

bool CalibCheckOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (root.empty()) return fail("the dataset root (ROOT) is required");
  if (!split.empty() && split != "train" && split != "test") return fail("--split must be train or test");
  if (!(min_translation_m > 0)) return fail("min_translation_m must be > 0");
  if (max_gap < 1 || max_pairs < 1) return fail("max_gap and max_pairs must be >= 1");
  if (!(ransac_threshold_px > 0)) return fail("ransac_threshold_px must be > 0");
  if (min_inliers < 8) return fail("min_inliers must be >= 8");
  if (!(min_spread_fraction >= 0 && min_spread_fraction < 1)) return fail("min_spread_fraction must be in [0, 1)");
  if (min_pairs < 1) return fail("min_pairs must be >= 1");
  if (max_planes < 1) return fail("max_planes must be >= 1");
  if (!(max_residual_px > 0)) return fail("max_residual_px must be > 0");
  return tracking.Check(why);
}

CalibCheckResult RunCalibCheckImpl(const CalibCheckOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("calib check: " + why);
  const fs::path calibration = options.calibration.empty() ? options.root / "calibration.yaml" : options.calibration;
  std::error_code ec;
  if (!fs::exists(calibration, ec)) {
    throw UsageError("calib check: no bundle at " + calibration.string() +
                     " (pass --calib, or calibrate the rig first: org calib intrinsics, ground, odom-camera)");
  }
  const CalibrationBundle bundle = CalibrationBundle::ReadPartial(calibration);
  bundle.Require(BundleSection::kExtrinsics, calibration.string(), "calib check (the camera's motion from the odometry)");
  bundle.Require(BundleSection::kGround, calibration.string(), "calib check (the floor homography)");
  const Dataset dataset = Dataset::Open(options.root);
  const std::vector<SequenceId> ids = dataset.Sequences(options.split);
  if (ids.empty()) throw UsageError("calib check: no sequences under " + options.root.string());
  const fs::path report_dir = options.report_dir.empty() ? options.root / "calib_check" : options.report_dir;
  const cv::Mat grid = UndistortedPixelGrid(bundle.camera);
  const cv::Mat horizon = FloorMask(bundle.camera, bundle.ground, cv::Mat(), options.tracking);

  CalibCheckResult result;
  ProgressOptions po;
  po.quiet = options.quiet;
  Progress progress("calib check", ids.size(), po);
  for (const SequenceId& id : ids) {
    const Sequence seq = Sequence::Open(options.root, id);
    if (seq.size() > 0) {
      const cv::Mat first = seq.ReadImage(0);
      if (first.cols != bundle.camera.width || first.rows != bundle.camera.height) {
        throw FormatError(calibration.string(), "camera", "the bundle's camera is " + std::to_string(bundle.camera.width) +
                                                              "x" + std::to_string(bundle.camera.height) + ", the images of " +
                                                              id.ToString() + " are " + std::to_string(first.cols) + "x" +
                                                              std::to_string(first.rows));
      }
    }
    result.sequences.push_back(CheckSequence(seq, bundle, grid, horizon, options, report_dir, &result.files_written));
    const CheckVerdict v = result.sequences.back().verdict;
    result.passed += v == CheckVerdict::kPass;
    result.failed += v == CheckVerdict::kFail;
    result.undecidable += v == CheckVerdict::kUndecidable;
    progress.Add(1);
  }
  result.summary = Summary(options, calibration, result);
  WriteFileAtomic(report_dir / "summary.txt", result.summary);
  result.files_written.push_back(report_dir / "summary.txt");
  return result;
}

}  // namespace org::calib
