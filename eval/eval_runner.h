#pragma once

// `org eval`: runs the detector over the labelled frames of a split and
// measures it the paper's way (evaluation.h), for one scoring variant or, with
// `variants`, the paper's ablation side by side plus the classical baseline:
//
//   AR                         appearance forest only
//   AGR w/o homography error   AGR trained without feature 17 (if the model has it)
//   AGR w/o deviation angle    AGR trained without feature 18 (if the model has it)
//   AGR                        geometry forest wherever a box has geometry
//   AGR+AR                     the paper's AGFM (confidence-gated routing)
//   AGR+AR (feature H)         AGR+AR with the ground homography estimated
//                              from feature matches + RANSAC between I_t and
//                              I_s (feature_homography.h) instead of odometry;
//                              a pair where that fails is scored without
//                              geometry (AR), as a system using it would.
//
// Sequences are processed in order: each labelled frame t is paired with its
// earlier frame s by travelled distance (frame_pairing.h, true poses), both
// are prepared once, the analysis (edges, proposals, tracking, features) is
// shared by every odometry variant, and only scoring is repeated. Robustness
// options perturb the inputs: odometry noise on t's pose relative to s
// (perturbation.h), motion blur on both images (each frame its own
// direction, keyed by its name). Unlabelled frames are only read when they
// are some labelled frame's partner.
//
// At each variant's operating point the report also breaks ITPR down by
// obstacle type (from ROOT/sim_<split>.json, where a rendered root has one:
// obstacle_types.h) and by instance size, and gives ITPR / MIFP / TPR over
// the frames with a partner and over those without (instance_breakdown.h).

#include <filesystem>
#include <string>
#include <vector>

#include "eval/eval_report.h"
#include "eval/evaluation.h"
#include "eval/feature_homography.h"
#include "eval/miss_diagnosis.h"
#include "eval/perturbation.h"

namespace org::eval {

struct EvalOptions {
  std::string split = "test";            // dataset split to evaluate
  std::filesystem::path model_path;      // *.orgmodel (required)
  std::filesystem::path calib_path;      // empty: each root's calibration.yaml
  std::filesystem::path output_dir;      // report.json, roc.png, roc_<variant>.csv (required)
  std::filesystem::path reference_roc;   // optional authors-format CSV overlaid on the plot
  bool variants = false;                 // the ablation table + feature-H baseline
  std::string variant = "AGR+AR";        // the single variant without `variants`
  PerturbationOptions perturbation;
  EvaluationOptions metrics;
  FeatureHomographyOptions feature_homography;
  size_t max_frames = 0;                 // labelled frames evaluated, evenly spread (0 = all)
  int working_width = 0;                 // detector working width (0 = the model's)
  int tracking_width = 0;                // width LK tracks at (0 = the model's)
  double min_travel_m = 0;               // pairing distance (0 = the model's)
  // Proposals: ProposalOptions::refine_at_least_max_boxes and
  // refine_best_direction (false = the model's).
  bool refine_at_least_max_boxes = false;
  bool refine_best_direction = false;
  int large_boxes = -1;  // ProposalOptions::large_boxes (< 0 = the model's)
  float proposal_nms = -1;  // ProposalOptions::beta (<= 0 = detection's, DetectionProposalOptions)
  detect::FarFloorOverrides far_floor;  // the far-floor proposals' options (empty / < 0: the detector's)
  // > 0: evaluate only the labelled frames that have a partner at this
  // travel, so that runs with different min_travel_m score the same frames.
  double common_pair_travel_m = 0;
  double lost_fb_error = 0;              // fb error of lost points, 1920-wide px (0 = the default, 300)
  double confidence_threshold = -1;      // tau_gc (< 0 = the model's)
  // The step's yaw refined from the tracks (yaw_refinement.h): "model" (as
  // the model was trained), "on" or "off".
  std::string yaw_refinement = "model";
  // The map's score cut (< 0 = the paper's 0.25).
  double map_min_score = -1;
  // The map's normalisation, area opening, plane sweep and refinement
  // (probability_map.h, map_refinement.h): "" / < 0 = the detector's
  // defaults; normalisation "paper" and refine "none" are the paper's map.
  detect::MapOverrides map_overrides;
  int map_top_boxes = -1;            // < 0: the default tau_b (50)
  // Where instances are lost and false blobs lie (miss_diagnosis.h), for
  // `variant` (or AGR+AR with `variants`), at its operating point.
  bool diagnose = false;
  DiagnosisOptions diagnosis;
  bool quiet = false;                    // no progress lines
  bool Check(std::string* why) const;
};

// Runs the evaluation and writes the report files under options.output_dir.
// Throws org::Error (FormatError / UsageError) for bad inputs, naming them.
EvalReport RunEvalImpl(const std::vector<std::filesystem::path>& roots, const EvalOptions& options);

}  // namespace org::eval
