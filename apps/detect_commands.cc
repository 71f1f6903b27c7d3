// org train, org detect, org bench: the detector's commands
// (detect/trainer.h, detect/detect_runner.h).

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/command_groups.h"
#include "apps/dataset_inputs.h"
#include "apps/map_options.h"
#include "apps/proposal_options.h"
#include "capture/dataset/sequence.h"
#include "core/error.h"
#include "core/logging.h"
#include "detect/detect_runner.h"
#include "detect/edge_model_training.h"
#include "detect/trainer.h"
#include "sim/sim_sequence.h"

namespace org::apps {
namespace {

void AddTrainEdgesCommand(CLI::App& train) {
  struct Args {
    std::vector<std::string> roots;
    std::string output;
    detect::EdgeTrainingDataOptions data;
    detect::StructuredEdgeTrainOptions options;
  };
  auto args = std::make_shared<Args>();
  detect::StructuredEdgeTrainOptions& o = args->options;
  CLI::App* cmd = train.add_subcommand(
      "edges",
      "Train a structured edge forest (Dollar and Zitnick, ICCV 2013) for the detector's first\n"
      "stage, in OpenCV's model format (cv::ximgproc::StructuredEdgeDetection reads it too).\n"
      "Boundary truth per labelled frame: the renderer's object-id image where present (every wall,\n"
      "piece of furniture and obstacle its own region), else the label image. Floor texture,\n"
      "grout, shadows and reflections on the floor are one region, so the forest learns not to\n"
      "see them. Per frame and tree: patches centred on boundaries (positives) and away from them\n"
      "(negatives, half on the strongest image gradients); per node the structured labels become\n"
      "two classes by pixel-pair comparisons and PCA; Gini splits on 8-bit features. Then\n"
      "`org train ROOT --edges structured-forest --edge-model EDGES -o MODEL` trains the\n"
      "obstacle model on these edges, and detect/eval/bench use them through the model.\n"
      "Example: org train edges data/sim-train -o edges.yml.gz");
  AddDatasetInputs(cmd, "roots", &args->roots, &args->data.split, "Split to train on")->check(CLI::ExistingPath);
  cmd->add_option("-o,--output", args->output, "Edge model to write (.yml or .yml.gz)")->required();
  cmd->add_option("--working-width", args->data.working_width,
                  "Frames are resized to this width (px; the detector's working width)")
      ->capture_default_str();
  cmd->add_option("--every", args->data.every, "Use every k-th labelled frame of a sequence")->capture_default_str();
  cmd->add_option("--max-frames", args->data.max_frames, "At most this many frames (0 = all)")->capture_default_str();
  cmd->add_flag("!--no-object-ids", args->data.use_object_ids,
                "Boundary truth from the labels even where object-id images exist");
  cmd->add_option("--trees", o.forest.trees, "Trees in the forest")->capture_default_str();
  cmd->add_option("--trees-to-evaluate", o.forest.trees_to_evaluate,
                  "Trees evaluated per patch at inference (at most --trees)")
      ->capture_default_str();
  cmd->add_option("--positives", o.positives_per_frame, "Boundary patches per frame and tree")->capture_default_str();
  cmd->add_option("--negatives", o.negatives_per_frame, "Non-boundary patches per frame and tree")
      ->capture_default_str();
  cmd->add_option("--textured-negatives", o.textured_negative_share,
                  "Share of the negatives drawn on the strongest image gradients")
      ->capture_default_str();
  cmd->add_option("--obstacle-positives", o.obstacle_positive_share,
                  "Share of the positives drawn on obstacle outlines (label >= 2)")
      ->capture_default_str();
  cmd->add_option("--feature-fraction", o.feature_fraction, "Share of the 7228 feature ids each tree sees")
      ->capture_default_str();
  cmd->add_option("--max-depth", o.max_depth, "Deepest node")->capture_default_str();
  cmd->add_option("--min-child", o.min_child, "Fewest samples in a child of a split")->capture_default_str();
  cmd->add_option("--stride", o.forest.stride, "Stride between evaluated patches at inference (px)")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the samples, feature subsets and splits")->capture_default_str();
  cmd->callback([args, cmd] {
    // Fewer trees than the default evaluation count: evaluate them all unless told otherwise.
    if (cmd->count("--trees-to-evaluate") == 0) {
      args->options.forest.trees_to_evaluate = std::min(args->options.forest.trees_to_evaluate, args->options.forest.trees);
    }
    args->data.progress.quiet = GetVerbosity() == Verbosity::kQuiet;
    const std::vector<std::filesystem::path> roots(args->roots.begin(), args->roots.end());
    detect::RunTrainEdgesImpl(roots, args->output, args->data, args->options, std::cout);
  });
}

void AddTrainCommand(CLI::App& root) {
  struct Args {
    std::vector<std::string> roots;
    std::string output, edges = "gradient", edge_model, target = "box-iou";
    std::vector<std::string> excluded_features;  // default: detect::kRigDependentFeatures
    detect::TrainOptions options;
  };
  auto args = std::make_shared<Args>();
  detect::TrainOptions& o = args->options;
  // The command's defaults (session 6, issue 15 note): on a validation render
  // more negatives (8 off the floor, 32 at random) and one round of 10 hard
  // negatives per frame cut the false blobs per frame from 1.49 to 0.95; the
  // library's TrainOptions keep the authors' sampling (4 + 16, no mining).
  o.samples.negatives_off_floor = 8;
  o.samples.negatives_random = 32;
  o.hard_negatives.rounds = 1;
  o.hard_negatives.per_frame = 10;
  CLI::App* cmd = root.add_subcommand(
      "train",
      "Train the obstacle model (the paper's AGR and AR regression forests) on labelled frames.\n"
      "For every labelled frame with a partner frame at least --min-travel metres away: box\n"
      "proposals, their 24 features (the paper's 19: appearance + parallax against the odometry\n"
      "ground homography; where the box stands on the calibrated floor; and the height above it\n"
      "that the parallax gives), training samples\n"
      "and IoU targets as the authors select them; then AR (all but the parallax features, all\n"
      "samples) and AGR (all, samples with tracked edge points), less --exclude-features, 50 trees\n"
      "each. Prints samples, out-of-bag errors and a feature importance table. The model records\n"
      "the edges it was trained on (--edges, --edge-model); detection runs the same.\n"
      "`org train edges` trains the learned edge model (see its --help).\n"
      "Example: org train data/sim-train -o model.orgmodel --variants");
  // Not required here: `org train edges ...` has its own.
  AddDatasetInputs(cmd, "roots", &args->roots, &o.split, "Split to train on")->check(CLI::ExistingPath)->required(false);
  cmd->add_option("-o,--output", args->output, "Model file to write (*.orgmodel; required)");
  cmd->add_flag("--variants", o.variants,
                "Also train the ablation forests AGR-no-homography-error and AGR-no-deviation-angle");
  cmd->add_option("--edges", args->edges, "Edge stage: gradient or structured-forest (needs --edge-model)")
      ->check(CLI::IsMember({"gradient", "structured-forest"}))
      ->capture_default_str();
  cmd->add_option("--edge-model", args->edge_model, "Structured edge model (from `org train edges`)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--working-width", o.detector.working_width, "Working width in px (images are resized to it)")
      ->capture_default_str();
  cmd->add_option("--tracking-width", o.detector.tracking_width,
                  "Width in px of the images LK tracks the edge points on (0 = the working width; at most the\n"
                  "images' own width); finer than the working width resolves smaller parallax. Recorded in the\n"
                  "model; detect and eval use it")
      ->capture_default_str();
  cmd->add_option("--min-travel", o.detector.pairing.min_travel_m,
                  "Pairing: the partner is the most recent earlier frame at least this far away (m)")
      ->capture_default_str();
  cmd->add_option("--trees", o.forest.num_trees, "Trees per forest")->capture_default_str();
  cmd->add_option("--min-node-size", o.forest.min_node_size, "Nodes with at most this many samples are leaves")
      ->capture_default_str();
  cmd->add_option("--max-proposals", o.detector.max_proposals, "Strongest proposals per frame (0 = all)")
      ->capture_default_str();
  cmd->add_option("--max-frames", o.max_frames, "Stop after this many training frames (0 = all)")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the sample selection and the forests")->capture_default_str();
  cmd->add_option("--kappa", o.detector.proposals.kappa,
                  "EdgeBoxes' box size normalisation: objectness = edges inside / perimeter^kappa (smaller\n"
                  "favours larger boxes); the model records it and detection uses the same")
      ->capture_default_str();
  cmd->add_flag("--refine-max-boxes", o.detector.proposals.refine_at_least_max_boxes,
                "Proposals: refine as many of the best sliding windows as proposals are kept (--max-proposals)\n"
                "instead of the best 1000, so that no kept box is an unrefined window (finds the boxes of\n"
                "large straight-sided obstacles; about twice the proposal time); the model records it and\n"
                "detection uses the same");
  cmd->add_flag("--floor-start,!--no-floor-start", o.detector.tracker.start_at_floor_prediction,
               "Tracking: start each edge point's LK search at the floor homography's prediction H x\n"
               "(points below the horizon) instead of at x; the model records it and detection does the same")
      ->capture_default_str();
  cmd->add_option("--confidence-threshold", o.detector.confidence_threshold,
                  "tau_gc at detection: AGR+AR scores the boxes whose geometry confidence 1/sqrt(mean fb) is\n"
                  "below it with AR (the authors' 0.1; lost points count as fb 300 px of a 1920-wide image, so\n"
                  "below 1/sqrt(300) = 0.058 no box is routed for its confidence: AGR scores every box with\n"
                  "geometry, which measured better). The model records it and detection does the same")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--agr-min-confidence", o.agr_min_confidence,
                  "The AGR forest learns from the paired boxes whose geometry confidence reaches this (the\n"
                  "authors' tau_gc; boxes with many lost points would teach it noise); the rest train AR only")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-epipolar-residual", o.detector.parallax.max_epipolar_residual,
                  "Geometry: a tracked point further than this (working px) from its epipolar line is taken\n"
                  "as lost (the parallax of any point on x's ray runs along the line, so such a track followed\n"
                  "something else); 0 = off. The model records it and detection does the same")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--yaw-refinement,!--no-yaw-refinement", o.detector.yaw_refinement.enabled,
               "Geometry: refine the odometry step's yaw from the tracked points by the epipolar constraint\n"
               "(the residual across each point's epipolar line does not depend on its height), so that a\n"
               "heading error is not read as parallax; the model records it and detection does the same")
      ->capture_default_str();
  cmd->add_flag("--geometry-proposals,!--no-geometry-proposals", o.detector.geometry_proposals.enabled,
               "Proposals: on paired frames, also propose the boxes of the clusters of tracked edge points\n"
               "that stand above the floor by their parallax (detect/geometry_proposals.h): an obstacle\n"
               "whose outline runs on into floor lines gets no edge box of its own; the model records it\n"
               "and detection does the same")
      ->capture_default_str();
  cmd->add_option("--retry-from-x", o.detector.tracker.retry_from_x_fb_px,
                  "Tracking: a point tracked from the floor prediction that is lost or comes back more than\n"
                  "this many px off (forward-backward error) is tracked again from x, and the better track is\n"
                  "kept (a point on an obstacle near a low camera is far from the floor prediction); 0 = off.\n"
                  "The model records it and detection does the same")
      ->capture_default_str();
  cmd->add_option("--tracker-points", o.detector.tracker.max_points,
                  "Tracking: at most this many edge points per frame, evenly subsampled (0 = all); more\n"
                  "points give more boxes parallax and less noisy box means, for about 8 ms per 1000 on\n"
                  "this 2-core machine. The model records it and detection does the same")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--refine-best-direction", o.detector.proposals.refine_best_direction,
                "Proposals: each refinement step moves a box side to the better of its two trial positions\n"
                "(out or in), not the first that raises the objectness; the model records it and detection\n"
                "uses the same");
  cmd->add_option("--mirror-splits", o.detector.proposals.mirror_splits,
                  "Proposals: the upper half of each of this many best boxes is proposed too (an obstacle\n"
                  "and its reflection on a glossy floor form one outline, which EdgeBoxes proposes as one\n"
                  "box; detect/mirror_splits.h); 0 = off. The model records it and detection uses the same.\n"
                  "The default, 3000, splits every proposal scored at the default --max-proposals")
      ->capture_default_str();
  cmd->add_option("--large-boxes", o.detector.proposals.large_boxes,
                  "Proposals: a second search among boxes whose sides are at least --large-min-side of the\n"
                  "image's shorter side keeps this many of its best boxes too, on top of --max-proposals\n"
                  "(EdgeBoxes' objectness falls with size, so a large object of flat faces ranks below\n"
                  "thousands of small textured windows); 0 = off. The model records it and detection uses the same")
      ->capture_default_str();
  cmd->add_option("--large-min-side", o.detector.proposals.large_min_side,
                  "Least side of the large-box search's boxes, as a share of the image's shorter side")
      ->capture_default_str();
  cmd->add_flag("--unpaired-frames,!--no-unpaired-frames", o.unpaired_frames,
               "Labelled frames without a partner frame (stops, turns) also train the AR forest, which\n"
               "scores such frames at detection (off: skipped, as the authors)")
      ->capture_default_str();
  cmd->add_option("--target", args->target,
                  "Training target of a box: 'box-iou' (its IoU with the obstacle's bounding box: thin and\n"
                  "hollow shapes, whose pixels fill a fraction of any box, still get targets near 1) or\n"
                  "'pixel-iou' (its IoU with the obstacle's pixels, the authors')")
      ->capture_default_str()
      ->check(CLI::IsMember({"pixel-iou", "box-iou"}));
  cmd->add_option("--negatives-high-objectness", o.samples.negatives_high_objectness,
                  "Negatives per frame among boxes with high objectness and IoU < 0.01 with every obstacle")
      ->capture_default_str();
  cmd->add_option("--negatives-min-objectness", o.samples.negative_min_objectness,
                  "With --negatives-authors-draw: those negatives are drawn among boxes with objectness above this")
      ->capture_default_str();
  cmd->add_flag("--negatives-authors-draw", o.samples.negatives_high_objectness_random,
                "Draw those negatives at random above --negatives-min-objectness (the authors' train.m) instead "
                "of taking the ones of highest objectness");
  cmd->add_option("--negatives-random", o.samples.negatives_random,
                  "Negatives per frame drawn at random from the rest of the pool (boxes > 40% labelled)")
      ->capture_default_str();
  cmd->add_option("--negatives-off-floor", o.samples.negatives_off_floor,
                  "Also this many negatives per frame among boxes mostly (> 50%) on label 0: walls, furniture")
      ->capture_default_str();
  cmd->add_option("--hard-negative-rounds", o.hard_negatives.rounds,
                  "Hard-negative mining: after training, score every training frame's proposals with the\n"
                  "forests (AGR+AR routing), add per frame the --hard-negatives highest-scoring boxes\n"
                  "with IoU < 0.01 with every obstacle (pool or off-floor boxes, not samples yet) as\n"
                  "negatives and train again; this many rounds (0 = train once, as the authors)")
      ->capture_default_str();
  cmd->add_option("--hard-negatives", o.hard_negatives.per_frame,
                  "Hard-negative mining: boxes added per frame and round (> 0 with --hard-negative-rounds)")
      ->capture_default_str();
  std::vector<std::string> feature_names(detect::BoxFeatureNames().begin(), detect::BoxFeatureNames().end());
  feature_names.push_back("none");
  cmd->add_option("--exclude-features", args->excluded_features,
                  "Box features left out of every forest, by name, comma-separated, or none (detect/\n"
                  "box_features.h; the model records what each forest reads). The default leaves out the\n"
                  "box's position and size as shares of the image, a prior of the training rig's camera\n"
                  "pose and field of view, in favour of where it stands on the floor (floor_distance,\n"
                  "floor_bearing, metric_width, metric_height); `none` gives the forests all 24 features")
      ->delimiter(',')
      ->check(CLI::IsMember(feature_names))
      ->default_str(detect::BoxFeatureNamesOf(detect::TrainOptions().excluded_features));
  AddTrainEdgesCommand(*cmd);
  cmd->callback([args, cmd] {
    if (cmd->got_subcommand("edges")) return;
    if (args->roots.empty()) throw UsageError("train: give at least one dataset root (or `org train edges ...`)");
    if (args->output.empty()) throw UsageError("train: --output is required");
    if (args->edges == "structured-forest") {
      if (args->edge_model.empty()) throw UsageError("train: --edges structured-forest needs --edge-model");
      args->options.detector.edges.method = detect::EdgeMethod::kStructuredForest;
      args->options.detector.edges.model_path = args->edge_model;
    } else if (!args->edge_model.empty()) {
      throw UsageError("train: --edge-model is only used with --edges structured-forest");
    }
    args->options.samples.target = detect::SampleTargetFromString(args->target);
    if (cmd->count("--exclude-features") > 0) args->options.excluded_features.clear();
    for (const std::string& name : args->excluded_features) {
      if (name == "none") continue;
      const auto& names = detect::BoxFeatureNames();
      args->options.excluded_features.push_back(static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin()));
    }
    // `--hard-negative-rounds 0` alone turns mining off (the per-frame default goes with it).
    if (args->options.hard_negatives.rounds == 0 && cmd->count("--hard-negatives") == 0) {
      args->options.hard_negatives.per_frame = 0;
    }
    args->options.quiet = GetVerbosity() == Verbosity::kQuiet;
    const std::vector<std::filesystem::path> roots(args->roots.begin(), args->roots.end());
    detect::RunTrainImpl(roots, args->output, args->options, std::cout);
  });
}

void AddDetectCommand(CLI::App& root) {
  struct Args {
    std::vector<std::string> inputs;
    std::string model = "data/models/default.orgmodel", calib, output, proposal_order = "fused";
    detect::DetectRunOptions options;
  };
  auto args = std::make_shared<Args>();
  detect::DetectRunOptions& o = args->options;
  CLI::App* cmd = root.add_subcommand(
      "detect",
      "Detect obstacles in every frame of sequences. Writes, under OUT/<split>/<scene>/<seq>/,\n"
      "<frame>_prob.png (16-bit probability, p * 65535), <frame>_mask.png and <frame>_overlay.png\n"
      "(where a label exists: true positives green, false positives red, false negatives blue;\n"
      "otherwise obstacles outlined), and OUT/detections.jsonl with one JSON line per frame: each\n"
      "obstacle's box (px), score and floor footprint in the robot base frame (m).\n"
      "Example: org detect data/sample --model data/models/default.orgmodel -o out/");
  AddDatasetInputs(cmd, "inputs", &args->inputs, &o.split, "Only this split")->check(CLI::ExistingPath);
  cmd->add_option("--model", args->model, "Trained model (*.orgmodel)")->capture_default_str();
  cmd->add_option("--calib", args->calib, "Calibration bundle (default: ROOT/calibration.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "Output folder")->required();
  cmd->add_option("--variant", o.variant, "Scoring: AR, AGR, AGR-no-homography-error, AGR-no-deviation-angle, AGR+AR")
      ->capture_default_str();
  cmd->add_option("--working-width", o.working_width, "Working width in px (0 = the model's)")->capture_default_str();
  cmd->add_option("--tracking-width", o.tracking_width,
                  "Width in px of the images LK tracks on (0 = the model's; the model's 0 = the working width)")
      ->capture_default_str();
  cmd->add_option("--mask-threshold", o.mask_threshold,
                  "Mask = probability > this (the authors' figure; with the default floored map a frame whose\n"
                  "boxes all score low stays below it, where the paper's map would peak at 1)")
      ->capture_default_str();
  cmd->add_option("--min-travel", o.min_travel_m, "Pairing distance in m (0 = the model's)")->capture_default_str();
  cmd->add_option("--max-frames", o.max_frames, "At most this many frames per sequence (0 = all)")
      ->capture_default_str();
  AddMapOptions(cmd, &o.map);
  cmd->add_flag("!--no-images", o.write_images, "Write only detections.jsonl (no PNGs)");
  cmd->add_flag("--proposals", o.write_proposals,
                "Also write <frame>_proposals.csv: every proposal the detector scored, the relocalised\n"
                "ones included (header x,y,w,h,objectness; full-image pixels), best first by\n"
                "--proposals-order");
  cmd->add_option("--proposals-order", args->proposal_order,
                  "Order and objectness column of <frame>_proposals.csv: 'fused' (reciprocal rank fusion of\n"
                  "the two below, 1/(400 + detector rank) + 0.2/(400 + EdgeBoxes rank), scaled so that a box\n"
                  "first in both has 1: the detector's order for its first hundreds of boxes, with\n"
                  "EdgeBoxes' best brought in, for the obstacles the forests rank badly on a look they were\n"
                  "not trained on), 'detector' (the detector's score of each box, its forest's predicted\n"
                  "IoU with an obstacle: the forests re-rank the EdgeBoxes pool; a relocalised box at 0.3\n"
                  "times its score) or 'edgeboxes' (EdgeBoxes' objectness, the edge stage's own ranking,\n"
                  "without the relocalised boxes); detect/proposal_ranking.h")
      ->capture_default_str()
      ->check(CLI::IsMember({"fused", "detector", "edgeboxes"}));
  cmd->add_option("--relocalise", o.relocalise,
                  "Relocalisation: the side moves (each side one working pixel in or out) and share moves\n"
                  "(the bottom side in by a quarter and a half of the height, the top by a quarter: a box\n"
                  "reaching into the obstacle's reflection or shadow) of this many best boxes are scored\n"
                  "too and listed among the proposals, not painted into the map: they hedge EdgeBoxes'\n"
                  "boxes for a consumer matching at IoU 0.7 (detect/box_relocalisation.h; 0 = off; < 0 =\n"
                  "the detector's default, 50; the edge trims have their own count, --trims)")
      ->capture_default_str();
  cmd->add_option("--trims", o.trims,
                  "Edge trims: this many best boxes are also cut to their edges (each side moved in past\n"
                  "the rows or columns whose edge mass is under a quarter of the box's largest: a margin\n"
                  "of bare floor or faint texture around a thin obstacle), scored and listed as the\n"
                  "relocalised boxes are (detect/box_relocalisation.h; 0 = off; < 0 = the detector's\n"
                  "default, 200)")
      ->capture_default_str();
  cmd->add_option("--thin-boxes", o.thin_boxes,
                  "Thin boxes: a second search on the working edges for boxes 6 to 12 times wider than tall\n"
                  "(a cable on the floor; the pool's boxes stop at 6), keeping this many; those not listed\n"
                  "already are scored by the forests and listed among the proposals at their score, not\n"
                  "painted into the map (detect/thin_boxes.h; 0 = off; < 0 = the detector's default, 200)")
      ->capture_default_str();
  AddProposalNmsOption(cmd, &o.proposal_nms);
  AddFarFloorOptions(cmd, &o.far_floor);
  cmd->callback([args] {
    detect::DetectRunOptions options = args->options;
    options.model_path = args->model;
    options.calib_path = args->calib;
    options.output_dir = args->output;
    options.proposal_order = detect::ParseProposalOrder(args->proposal_order);
    options.quiet = GetVerbosity() == Verbosity::kQuiet;
    const std::vector<std::filesystem::path> inputs(args->inputs.begin(), args->inputs.end());
    const detect::DetectRunSummary summary = detect::RunDetectImpl(inputs, options);
    summary.Print(std::cout);
    std::cout << "wrote " << (options.output_dir / "detections.jsonl").string() << "\n";
  });
}

void AddBenchCommand(CLI::App& root) {
  struct Args {
    std::string model = "data/models/default.orgmodel", root;
    int width = 1920, height = 1080, repeats = 5, working_width = 0, tracking_width = 0, max_proposals = -1;
    float proposal_nms = -1;
    detect::FarFloorOverrides far_floor;
    int tracker_points = -1, tracker_window = -1, tracker_iterations = -1;
    bool sequential = false;
    detect::MapOverrides map;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "bench",
      "Time the detector on one frame pair: per-stage milliseconds (median of --repeats runs after\n"
      "a warm-up), the total, and the peak resident memory. The proposals and the far-floor\n"
      "proposals run beside the tracking, parallax and plane sweep, as in detection, so their times\n"
      "overlap and the total is less than the sum (--sequential: one after the other). The pair is\n"
      "the first frame with a partner of the first sequence of --root, or, without --root, two\n"
      "frames rendered by the simulator at --width x --height (default 1920x1080).");
  cmd->add_option("--model", args->model, "Trained model (*.orgmodel)")->capture_default_str();
  cmd->add_option("--root", args->root, "Take the pair from this dataset root")->check(CLI::ExistingDirectory);
  cmd->add_option("--width", args->width, "Rendered width (px)")->capture_default_str();
  cmd->add_option("--height", args->height, "Rendered height (px)")->capture_default_str();
  cmd->add_option("--repeats", args->repeats, "Timed runs")->capture_default_str();
  cmd->add_option("--working-width", args->working_width, "Working width in px (0 = the model's)")
      ->capture_default_str();
  cmd->add_option("--tracking-width", args->tracking_width,
                  "Width in px of the images LK tracks on (0 = the model's; the model's 0 = the working width)")
      ->capture_default_str();
  AddProposalNmsOption(cmd, &args->proposal_nms);
  AddFarFloorOptions(cmd, &args->far_floor);
  cmd->add_option("--max-proposals", args->max_proposals, "Proposals scored (-1 = the default)")
      ->capture_default_str();
  cmd->add_option("--tracker-points", args->tracker_points,
                  "Most edge points tracked (-1 = the default, 0 = all)")
      ->capture_default_str();
  cmd->add_option("--tracker-window", args->tracker_window, "LK window side in px, odd (-1 = the default)")
      ->capture_default_str();
  cmd->add_option("--tracker-iterations", args->tracker_iterations,
                  "LK iterations per pyramid level (-1 = the default)")
      ->capture_default_str();
  cmd->add_flag("--sequential", args->sequential,
               "Run the appearance branch (proposals, far-floor proposals) and then the geometry branch\n"
               "(tracking, parallax, plane sweep), not both at once as detection does: each stage's time is\n"
               "then its own, and the total their sum (detect/detector.h DetectorOptions::concurrent_branches)");
  AddMapOptions(cmd, &args->map);
  cmd->callback([args] {
    const detect::ObstacleModel model = detect::ObstacleModel::Load(args->model);
    detect::DetectorOptions options = detect::DetectorOptions::FromModel(model);
    if (args->working_width > 0) options.working_width = args->working_width;
    if (args->tracking_width > 0) options.tracking_width = args->tracking_width;
    if (args->max_proposals >= 0) options.max_proposals = args->max_proposals;
    if (args->proposal_nms > 0) options.proposals.beta = args->proposal_nms;
    args->far_floor.ApplyTo(&options.far_floor);
    if (args->tracker_points >= 0) options.tracker.max_points = args->tracker_points;
    if (args->tracker_window >= 0) options.tracker.window = args->tracker_window;
    if (args->tracker_iterations >= 0) options.tracker.max_iterations = args->tracker_iterations;
    options.concurrent_branches = !args->sequential;
    std::string why;
    if (!args->map.Check(&why)) throw UsageError("bench: " + why);
    args->map.ApplyTo(&options.map);
    cv::Mat image_s, image_t;
    Rigid3 pose_s, pose_t;
    CalibrationBundle calibration;
    if (!args->root.empty()) {
      const DatasetSelection selection = ResolveDatasetPath(args->root);
      if (selection.sequences.empty()) throw Error("no sequences under " + args->root);
      const Sequence sequence = Sequence::Open(selection.root, selection.sequences.front());
      std::vector<Rigid3> poses;
      for (const Frame& f : sequence.frames()) poses.push_back(f.odometry.odom_from_base);
      const auto pairs = detect::PairSequence(poses, options.pairing);
      size_t t = 0;
      while (t < pairs.size() && !pairs[t]) ++t;
      if (t == pairs.size()) throw Error("no frame of " + sequence.id().ToString() + " has a partner frame");
      image_s = sequence.ReadImage(*pairs[t]);
      image_t = sequence.ReadImage(t);
      pose_s = poses[*pairs[t]];
      pose_t = poses[t];
      calibration = CalibrationBundle::Read(selection.root / "calibration.yaml");
    } else {
      sim::SimSequenceSpec spec;
      spec.width = args->width;
      spec.height = args->height;
      spec.frames = 2;
      spec.step = std::max(0.06, options.pairing.min_travel_m * 1.2);
      Log().info("bench: rendering a {}x{} frame pair", spec.width, spec.height);
      const sim::SimSequence seq = sim::RenderSimSequence(spec);
      image_s = seq.images[0];
      image_t = seq.images[1];
      pose_s = seq.odom_from_base[0];
      pose_t = seq.odom_from_base[1];
      calibration = seq.calibration;
    }
    const detect::Detector detector(options, calibration, model);
    const detect::BenchResult result =
        detect::RunBenchImpl(detector, image_s, pose_s, image_t, pose_t, args->repeats);
    result.Print(std::cout);
  });
}

}  // namespace

void AddDetectCommands(CLI::App& root) {
  AddTrainCommand(root);
  AddDetectCommand(root);
  AddBenchCommand(root);
}

}  // namespace org::apps
