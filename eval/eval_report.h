#pragma once

// The result of `org eval`: per variant (the paper's ablation plus the
// feature-homography baseline) the 201-row ROC curve, the operating point at
// FPR ~ 2% (threshold, TPR, FPR, ITPR, MIFP), frame counts and timings; as
// OUTDIR/report.json, OUTDIR/roc_<slug>.csv (the authors' CSV columns),
// OUTDIR/roc.png (with --diagnose also OUTDIR/diagnosis.json: the
// DiagnosisSummary of miss_diagnosis.h plus "variant"), and a table like the
// paper's Table 4:
//
//   variant                     ITPR %   MIFP   TPR %   FPR %   thresh
//   AR                           64.47   1.86   61.39    2.00    0.515
//
// After it (BreakdownTable, for one variant: AGR+AR, or the single one) ITPR
// by obstacle type and size and the metrics over the frames with and without
// a partner frame, at that variant's operating point (instance_breakdown.h).
//
// JSON ("format": "org-eval-report/1"):
//   {format, created, roots[], split, model, calibration, mifp_rule,
//    perturbation{...}, frames, frames_with_pair, target_fpr,
//    timings_ms{analysis_mean, prepare_mean, tracking_mean, metrics_mean, total_s},
//    variants[{name, slug, description, frames, frames_with_geometry,
//              operating_point{threshold,tpr,fpr,itpr,mifp},
//              curve[{threshold,tpr,fpr,itpr,mifp} x 201],
//              timings_ms{score_mean}, homography{...}?,
//              routing{boxes, by_agr, ar_no_geometry, ar_low_confidence, share_ar},
//              by_type[{type, instances, found, itpr}]? (roots with sim_<split>.json),
//              by_size[{size, instances, found, itpr}],
//              paired{frames, gt_instances, itpr, mifp, tpr, fpr}, unpaired{...}}],
//    confidence{tau_gc, points, tracked, boxes_with_geometry, boxes_below_tau,
//               fb_median_px, fb_p90_px, fb_p99_px, confidence_p01,
//               confidence_p10, confidence_median, lost_share_mean},
//    yaw_refinement{enabled, pairs, applied, abs_median_rad, abs_p90_rad,
//                   abs_max_rad},
//    detector{working_width, tracking_width, min_travel_m,
//             refine_at_least_max_boxes, refine_best_direction, map,
//             map_min_score, ...},
//    deviation_separability{auc, obstacle_boxes, floor_boxes,
//                           obstacle_median_rad, floor_median_rad}?,
//    reference{file, operating_point}?}

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/evaluation.h"
#include "eval/instance_breakdown.h"

namespace org::eval {

// How well the feature-matched H agrees with the odometry H (baseline only).
struct HomographyStats {
  size_t attempts = 0;
  size_t failures = 0;                  // no H (too few matches / inliers)
  double mean_discrepancy_px = 0;       // vs. the odometry H over the floor region, successes only
  double median_discrepancy_px = 0;
  double mean_inlier_ratio = 0;         // inliers / matches
  double mean_ms = 0;
  std::vector<double> discrepancies_px; // per success (not written to JSON)
};

// Which forest scored the boxes of a variant (reference_notes item 7).
struct RoutingStats {
  size_t boxes = 0;               // boxes scored, all frames
  size_t by_agr = 0;              // scored by the geometry forest
  size_t ar_no_geometry = 0;      // AR: frame without partner or no tracked point in the box
  size_t ar_low_confidence = 0;   // AR: confidence below tau_gc (AGR+AR only)
  double ShareAR() const { return boxes > 0 ? 1.0 - static_cast<double>(by_agr) / boxes : 0.0; }
};

// What the confidence Lambda = 1/sqrt(mean fb) looks like on the evaluated
// pairs (odometry analysis): why a box is or is not routed to AR.
struct ConfidenceStats {
  double tau_gc = 0.1;
  size_t points = 0, tracked = 0;          // edge points of paired frames / tracked both ways
  size_t boxes_with_geometry = 0;
  size_t boxes_below_tau = 0;              // confidence < tau_gc
  double fb_median_px = 0, fb_p90_px = 0, fb_p99_px = 0;       // tracked points (working px)
  double confidence_p01 = 0, confidence_p10 = 0, confidence_median = 0;  // boxes with geometry
  double lost_share_mean = 0;              // mean share of untracked points per box with geometry
};

// The odometry step's yaw refinement (detect/yaw_refinement.h) on the
// evaluated pairs: how far the tracks turned the odometry's heading.
struct YawRefinementStats {
  bool enabled = false;
  size_t pairs = 0, applied = 0;           // analysed pairs / those corrected
  double abs_median_rad = 0, abs_p90_rad = 0, abs_max_rad = 0;  // |correction| of the corrected ones
};

struct VariantResult {
  std::string name;         // "AR", "AGR", ..., "AGR+AR", "AGR+AR (feature H)"
  std::string slug;         // file-name form: "ar", "agr-ar", "agr-ar-feature-h"
  std::string description;
  RocCurve curve;
  size_t operating_index = 0;
  RocPoint operating;
  size_t frames_with_geometry = 0;  // frames whose boxes could use AGR
  double score_ms_mean = 0;
  std::optional<HomographyStats> homography;
  RoutingStats routing;
  // At the operating point: ITPR by type and size, paired / unpaired frames.
  std::optional<BreakdownSummary> breakdown;
};

struct EvalReport {
  std::vector<std::string> roots;
  std::string split;
  std::string model;
  std::string calibration;
  std::string mifp_rule;
  std::string perturbation;       // PerturbationOptions::Describe()
  nlohmann::json perturbation_json;
  double target_fpr = 0.02;
  nlohmann::json detector;        // the detector settings evaluated (map variant, widths, ...)
  size_t frames = 0;
  size_t frames_with_pair = 0;
  double analysis_ms_mean = 0;   // per labelled frame: preparing its images, analysis (all odometry work)
  double prepare_ms_mean = 0;    // Detector::Prepare per image read (resize, grey, tracking pyramid)
  double tracking_ms_mean = 0;   // LK of the edge points per frame with a pair (odometry analysis)
  double metrics_ms_mean = 0;
  double total_seconds = 0;
  ConfidenceStats confidence;
  YawRefinementStats yaw_refinement;
  // Per-box deviation angle, obstacle boxes against floor boxes
  // (deviation_separability.h); null without an odometry variant.
  nlohmann::json deviation_separability;
  std::vector<VariantResult> variants;
  // The reference curve given with --reference-roc (not a variant).
  std::optional<std::string> reference_file;
  std::optional<RocCurve> reference;
  // --diagnose: where the diagnosed variant loses instances (miss_diagnosis.h),
  // written as OUTDIR/diagnosis.json; its table is printed after the main one.
  std::optional<nlohmann::json> diagnosis;
  std::string diagnosis_variant;
  std::string diagnosis_table;
  // The variant whose breakdown BreakdownTable prints.
  std::string breakdown_variant;

  nlohmann::json ToJson() const;
  // The paper-style table (one row per variant, then the reference).
  std::string Table() const;
  // The breakdown of `breakdown_variant` ("" when it has none).
  std::string BreakdownTable() const;
  // report.json, roc_<slug>.csv per variant, roc.png (all curves, reference dashed).
  void Write(const std::filesystem::path& output_dir) const;
};

// Fills operating_index / operating of a variant from its curve.
void SetOperatingPoint(VariantResult* variant, double target_fpr);
// "AGR+AR (feature H)" -> "agr-ar-feature-h".
std::string SlugOf(const std::string& name);
nlohmann::json RocPointToJson(const RocPoint& p);

}  // namespace org::eval
