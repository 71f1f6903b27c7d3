// org eval: the paper's evaluation of a trained model on a labelled split
// (eval/eval_runner.h): ROC curve, operating point at FPR ~ 2%, ablation
// variants, the feature-homography baseline, robustness perturbations.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/command_groups.h"
#include "apps/dataset_inputs.h"
#include "apps/map_options.h"
#include "apps/proposal_options.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/atomic_file.h"
#include "eval/eval_runner.h"
#include "eval/proposal_recall.h"

namespace org::apps {
namespace {

struct EvalCommand {
  std::vector<std::string> roots;
  eval::EvalOptions options;
  std::string mifp_rule = "paper";
  std::string features = "sift";
};

int RunEval(const EvalCommand& cmd) {
  eval::EvalOptions options = cmd.options;
  options.metrics.mifp_rule = eval::MifpRuleFromString(cmd.mifp_rule);
  if (cmd.features == "orb") {
    options.feature_homography.features = eval::FeatureType::kOrb;
  } else if (cmd.features != "sift") {
    throw UsageError("--features: expected 'sift' or 'orb', got '" + cmd.features + "'");
  }
  options.quiet = options.quiet || GetVerbosity() == Verbosity::kQuiet;
  std::vector<std::filesystem::path> roots(cmd.roots.begin(), cmd.roots.end());
  const eval::EvalReport report = eval::RunEvalImpl(roots, options);
  std::fputs(report.Table().c_str(), stdout);
  const std::string breakdown = report.BreakdownTable();
  if (!breakdown.empty()) std::printf("\n%s", breakdown.c_str());
  if (report.diagnosis) std::printf("\n%s", report.diagnosis_table.c_str());
  std::printf("wrote %s, %s and roc_<variant>.csv\n", (options.output_dir / "report.json").string().c_str(),
              (options.output_dir / "roc.png").string().c_str());
  return 0;
}

struct EvalProposalsCommand {
  std::vector<std::string> roots;
  std::string split = "test";
  std::string proposals_dir;
  std::string json_path;
  eval::ProposalRecallOptions options;
};

// org eval proposals: the recall table of org detect --proposals' CSVs.
void AddEvalProposalsCommand(CLI::App& eval) {
  auto cmd = std::make_shared<EvalProposalsCommand>();
  CLI::App* sub = eval.add_subcommand(
      "proposals",
      "Proposal recall of the <frame>_proposals.csv files that `org detect --proposals` wrote,\n"
      "scored as a check outside the project scores them: obstacle instances are the 8-connected\n"
      "components of label > 1 at the image's own size, and one is found by the first N rows of\n"
      "its frame's CSV when one of them has box IoU >= t with its bounding box. Prints recall (%)\n"
      "for every N of --tops and t of --ious, over all instances, the small ones (< --small-area\n"
      "px at 1920x1080, scaled by the image area) and the others, and per obstacle type on\n"
      "rendered roots (ROOT/sim_<split>.json). Labelled frames without a CSV are left out and\n"
      "counted.\n"
      "Example: org detect data/val --split test --proposals --no-images -o det/ &&\n"
      "         org eval proposals data/val --proposals det/");
  AddDatasetInputs(sub, "roots", &cmd->roots, &cmd->split, "Split to score")->check(CLI::ExistingPath)->required();
  sub->add_option("--proposals", cmd->proposals_dir,
                  "The output folder of org detect --proposals (its <split>/<scene>/<seq>/ folders)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--tops", cmd->options.tops, "Rows counted, increasing, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--ious", cmd->options.ious, "Box IoU a match needs, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--small-area", cmd->options.small_area_1080p,
                  "Instances under this many px at 1920x1080 are small")
      ->capture_default_str();
  sub->add_option("--json", cmd->json_path, "Also write the table as JSON to this file");
  sub->callback([cmd] {
    std::vector<std::filesystem::path> roots(cmd->roots.begin(), cmd->roots.end());
    const eval::ProposalRecallRun run = eval::RunProposalRecall(roots, cmd->split, cmd->proposals_dir, cmd->options,
                                                                GetVerbosity() == Verbosity::kQuiet);
    std::fputs(run.recall.Table().c_str(), stdout);
    std::printf("%zu of %zu labelled frames scored (%zu without a CSV, left out)\n", run.recall.frames(),
                run.labelled_frames, run.missing_csv);
    if (!cmd->json_path.empty()) {
      nlohmann::json j = run.recall.Json();
      j["labelled_frames"] = run.labelled_frames;
      j["missing_csv"] = run.missing_csv;
      WriteFileAtomic(cmd->json_path, j.dump(2) + "\n");
      std::printf("wrote %s\n", cmd->json_path.c_str());
    }
  });
}

}  // namespace

void AddEvalCommands(CLI::App& root) {
  auto cmd = std::make_shared<EvalCommand>();
  eval::EvalOptions& o = cmd->options;
  CLI::App* eval = root.add_subcommand(
      "eval",
      "Evaluate a trained model on the labelled frames of a dataset split, as the paper does.\n"
      "Metrics (pooled over all frames, thresholds 0, 0.005, ..., 1 on the probability map):\n"
      "pixel TPR/FPR (label 0 ignored), ITPR (share of GT obstacles, 8-connected components of\n"
      "label > 1, more than 50% covered) and MIFP (predicted blobs less than 50% on obstacles,\n"
      "per frame), reported at the threshold whose FPR is nearest 2%.\n"
      "Writes OUTDIR/report.json, OUTDIR/roc.png and OUTDIR/roc_<variant>.csv (the authors'\n"
      "CSV columns) and prints a table like the paper's; then, for AGR+AR (or --variant), ITPR by\n"
      "obstacle type (rendered roots: ROOT/sim_<split>.json) and by size, and ITPR/MIFP/TPR over the\n"
      "frames with a partner frame and over those without, at its operating point (all variants'\n"
      "are in report.json).\n"
      "`org eval proposals` scores the proposals CSVs of `org detect --proposals` (see its --help).\n"
      "Example: org eval data/sim-test --model model.orgmodel -o eval/ --variants");
  AddDatasetInputs(eval, "roots", &cmd->roots, &o.split, "Split to evaluate")
      ->required(false)  // not with `org eval proposals`: the callback checks
      ->check(CLI::ExistingPath);
  eval->add_option("--model", o.model_path, "Trained model (*.orgmodel, from org train; required)")
      ->check(CLI::ExistingFile);
  eval->add_option("--calib", o.calib_path, "Calibration bundle for every root (default: ROOT/calibration.yaml)")
      ->check(CLI::ExistingFile);
  eval->add_option("-o,--output", o.output_dir, "Output folder (created; required)");
  eval->add_flag("--variants", o.variants,
                 "Run the paper's ablation side by side: AR, AGR w/o homography error, AGR w/o deviation\n"
                 "angle, AGR, AGR+AR, plus the baseline AGR+AR with H from feature matches (RANSAC)");
  eval->add_option("--variant", o.variant, "Single variant without --variants: AR, AGR, AGR-no-homography-error, "
                                           "AGR-no-deviation-angle, AGR+AR")
      ->capture_default_str();
  eval->add_option("--odom-noise-translation", o.perturbation.odom_noise_translation,
                   "Odometry noise: max relative error of each frame pair's translation (0.05 = 5%)")
      ->capture_default_str();
  eval->add_option("--odom-noise-translation-min", o.perturbation.odom_noise_translation_min,
                   "Lower bound of that error's magnitude (the paper's [5%,10%] band: min 0.05, max 0.10)")
      ->capture_default_str();
  eval->add_option("--odom-noise-rotation", o.perturbation.odom_noise_rotation,
                   "Odometry noise: max yaw error per frame pair (rad)")
      ->capture_default_str();
  eval->add_option("--odom-noise-rotation-min", o.perturbation.odom_noise_rotation_min,
                   "Lower bound of the yaw error's magnitude (rad)")
      ->capture_default_str();
  eval->add_option("--motion-blur", o.perturbation.motion_blur_kernel,
                   "Motion blur: k x k line kernel at a random direction per frame (0 = off)")
      ->capture_default_str();
  eval->add_option("--seed", o.perturbation.seed, "Seed of the perturbations")->capture_default_str();
  eval->add_option("--mifp-compat", cmd->mifp_rule,
                   "MIFP rule: 'paper' (a blob is false when < 50% of it is on obstacles) or 'authors'\n"
                   "(the released MATLAB code's behaviour, which counts nearly every blob as false)")
      ->capture_default_str();
  eval->add_option("--target-fpr", o.metrics.target_fpr, "FPR of the operating point")->capture_default_str();
  eval->add_option("--reference-roc", o.reference_roc,
                   "A ROC CSV (thresh,TPR,FPR,ITPR_IDR,MIFP_IFP) to overlay, e.g. the authors' released curve")
      ->check(CLI::ExistingFile);
  eval->add_option("--max-frames", o.max_frames, "Evaluate at most N labelled frames, evenly spread (0 = all)")
      ->capture_default_str();
  eval->add_option("--working-width", o.working_width, "Detector working width in px (0 = the model's)")
      ->capture_default_str();
  eval->add_option("--tracking-width", o.tracking_width,
                   "Width in px of the images LK tracks the edge points on (0 = the model's; the model's 0 =\n"
                   "the working width; at most the images' own width); the parallax and features stay in\n"
                   "working pixels")
      ->capture_default_str();
  eval->add_flag("--refine-max-boxes", o.refine_at_least_max_boxes,
                 "Proposals: refine as many sliding windows as proposals are kept (off = the model's, as\n"
                 "trained; see `org train --refine-max-boxes`)");
  AddProposalNmsOption(eval, &o.proposal_nms);
  AddFarFloorOptions(eval, &o.far_floor);
  eval->add_option("--large-boxes", o.large_boxes,
                   "Proposals: boxes kept from the large-box search on top of the others (< 0 = the model's, as\n"
                   "trained; 0 = off; see `org train --large-boxes`)")
      ->capture_default_str();
  eval->add_flag("--refine-best-direction", o.refine_best_direction,
                 "Proposals: refinement moves a side to the better of its two trial positions (off = the\n"
                 "model's, as trained; see `org train --refine-best-direction`)");
  eval->add_option("--min-travel", o.min_travel_m,
                   "Pairing: the partner is the most recent earlier frame at least this far away (m; 0 = the "
                   "model's, as trained)")
      ->capture_default_str();
  eval->add_option("--common-pair-travel", o.common_pair_travel_m,
                   "Evaluate only the labelled frames that have a partner at this travel (m), so that runs with "
                   "different --min-travel score the same frames (0 = off)")
      ->capture_default_str();
  eval->add_option("--lost-fb-error", o.lost_fb_error,
                   "Forward-backward error given to points the tracker loses (px of a 1920-wide image; 0 = the "
                   "detector's default, 300); "
                   "it bounds the confidence 1/sqrt(mean fb) from below")
      ->capture_default_str();
  eval->add_option("--confidence-threshold", o.confidence_threshold,
                   "tau_gc: boxes with confidence below it are scored by AR in AGR+AR (< 0 = the model's, as\n"
                   "trained; 0.1 in models before session 11)")
      ->capture_default_str();
  eval->add_option("--yaw-refinement", o.yaw_refinement,
                   "The odometry step's yaw refined from the tracked points by the epipolar constraint before\n"
                   "the parallax is measured (detect/yaw_refinement.h): 'model' (as the model was trained),\n"
                   "'on' or 'off'")
      ->capture_default_str()
      ->check(CLI::IsMember({"model", "on", "off"}));
  eval->add_option("--map-min-score", o.map_min_score,
                   "Boxes scoring at or below this are left out of the map (< 0 = the paper's 0.25; 0 = no cut)")
      ->capture_default_str();
  AddMapOptions(eval, &o.map_overrides);
  eval->add_option("--map-refine-gamma", o.map_overrides.refine_gamma,
                   "Exponent of the colour refinement's weight P^gamma (< 0 = the default, 2)")
      ->capture_default_str();
  eval->add_option("--map-refine-min-weight", o.map_overrides.refine_min_weight,
                   "Least weight a refined box gives a pixel of its own (< 0 = the default, 0.3)")
      ->capture_default_str();
  eval->add_option("--map-refine-smoothing", o.map_overrides.refine_smoothing,
                   "Gaussian sigma of the colour weights, as a share of the box's shorter side (< 0 = the default, 0.06)")
      ->capture_default_str();
  eval->add_option("--map-top-boxes", o.map_top_boxes, "Boxes painted into the map, best first (tau_b; < 0 = the default, 50)")
      ->capture_default_str();
  eval->add_option("--features", cmd->features, "Feature type of the feature-homography baseline: sift or orb")
      ->capture_default_str();
  eval->add_option("--feature-ransac-px", o.feature_homography.ransac_threshold_px,
                   "RANSAC reprojection threshold of the baseline (px)")
      ->capture_default_str();
  eval->add_flag("--diagnose", o.diagnose,
                 "Also say where ground-truth obstacles are lost (no proposal at IoU 0.5, low forest score,\n"
                 "dropped by NMS / top-50, or map below the operating threshold), by size and, on rendered\n"
                 "roots (ROOT/sim_<split>.json), by obstacle type, and where the false blobs lie (near an\n"
                 "obstacle, at a wall, on the floor); writes OUTDIR/diagnosis.json (each instance with its\n"
                 "frame, box, cause and type).\n"
                 "Diagnoses --variant, or AGR+AR with --variants; keeps every frame's map in memory");
  AddEvalProposalsCommand(*eval);
  eval->callback([cmd, eval] {
    if (eval->got_subcommand("proposals")) return;
    if (cmd->roots.empty()) throw UsageError("eval: give at least one dataset root (or `org eval proposals ...`)");
    if (cmd->options.model_path.empty()) throw UsageError("eval: --model is required");
    if (cmd->options.output_dir.empty()) throw UsageError("eval: -o/--output is required");
    RunEval(*cmd);
  });
}

}  // namespace org::apps
