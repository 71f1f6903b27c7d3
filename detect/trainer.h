#pragma once

// Training of the obstacle model (`org train`): for every labelled frame of
// the chosen split that has a partner frame (frame_pairing.h), the detector's
// analysis (proposals, features, geometry) at the working resolution, the
// training samples of training_samples.h against the label (resized to the
// working resolution, nearest neighbour), then the forests:
//   AR  on every feature but the parallax (17, 18) of every sample,
//   AGR on all features of the samples with a tracked edge point inside and
//   confidence >= TrainOptions::agr_min_confidence (TrainsGeometryForest;
//   the authors' code selects them so, with their tau_gc 0.1, which is also
//   their routing cut; here detection routes by the model's
//   confidence_threshold, 0 by default: AGR, taught on reliable geometry,
//   scores every box with geometry better than AR does),
//   with `variants` also AGR-no-homography-error / AGR-no-deviation-angle
//   on the AGR samples without feature 17 / 18.
// (both less TrainOptions::excluded_features). Frames without a partner are
// skipped (reference_notes item 3), or train AR only (unpaired_frames).
// Optionally (hard_negatives.rounds > 0; hard_negative_mining.h) the forests
// are trained again, each round with the K highest-scoring target-0 boxes
// per frame that are not samples yet added as negatives; the frames'
// candidate boxes and features are kept from the one analysis per frame.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "detect/detector.h"
#include "detect/hard_negative_mining.h"
#include "detect/obstacle_model.h"
#include "detect/regression_forest.h"
#include "detect/training_samples.h"

namespace org::detect {

// The detector's defaults for training a new model: those of
// DetectorOptions, with the upper half of every scored proposal proposed too
// (ProposalOptions::mirror_splits = max_proposals, detect/mirror_splits.h):
// on the ORG-like low-rig validation render it found 45.6% of the obstacles
// against 41.5%, and the same share elsewhere (issue 15 note, session 9).
DetectorOptions TrainingDetectorDefaults();

struct TrainOptions {
  DetectorOptions detector = TrainingDetectorDefaults();  // working width, edges, proposals, pairing, tracker
  // The AGR forest learns from the paired boxes whose geometry confidence
  // 1/sqrt(mean fb) reaches this (the authors' tau_gc, 0.1): boxes with many
  // lost points teach it noise. Detection routes by the model's
  // confidence_threshold instead (detector.confidence_threshold, 0 by
  // default: AGR scores every box with geometry; it scores them better than
  // AR, issue 15 note, session 11).
  double agr_min_confidence = 0.1;
  TrainingSampleOptions samples;
  HardNegativeOptions hard_negatives;  // rounds 0 (default): train once, as the authors
  ForestOptions forest;              // 50 trees, mtry floor(D/3), node size 5
  std::string split = "train";       // "" = every split
  bool variants = false;             // also the two ablation forests
  // Box features (box_features.h indices) left out of every forest; the
  // model records which features each forest reads, so detection needs
  // nothing else. By default the box's position and size as shares of the
  // image (kRigDependentFeatures): a prior of the training rig's camera pose
  // and field of view that misses obstacles where a camera pitched otherwise
  // sees them; the floor position 19..22 says the same rig-independently
  // (issue 15 note, session 8).
  std::vector<int> excluded_features{kRigDependentFeatures.begin(), kRigDependentFeatures.end()};
  // Labelled frames without a partner frame (stops, turns in place) train
  // the AR forest, which scores every box of such frames at detection; off:
  // they are skipped (the authors' training uses paired frames only).
  bool unpaired_frames = false;
  int max_frames = 0;                // stop after this many frames (0 = all; for quick runs)
  uint64_t seed = 1;                 // sample selection and forests
  bool quiet = false;                // no progress lines
  bool Check(std::string* why) const;
};

// The features forest `forest_name` reads (FeatureIndicesOf) without the
// `excluded` ones.
std::vector<int> ForestFeatures(const std::string& forest_name, const std::vector<int>& excluded);
// Whether some feature computed through the ground plane (19..23:
// kFirstGroundFeature..kLastGroundFeature) is not `excluded` (then the
// training roots need a ground plane).
bool ReadsGroundFeatures(const std::vector<int>& excluded);

struct ForestReport {
  std::string name;
  std::vector<int> feature_indices;
  ForestSummary summary;
};

// One round of hard-negative mining and the training after it.
struct HardNegativeReport {
  HardNegativeRound mined;
  size_t samples_ar_before = 0, samples_ar_after = 0;
  size_t samples_agr_before = 0, samples_agr_after = 0;
  double mining_seconds = 0;         // scoring and selection
  double train_seconds = 0;          // the forests after it
};

struct TrainSummary {
  size_t sequences = 0;
  size_t labelled_frames = 0;
  size_t frames_used = 0;
  size_t frames_without_pair = 0;
  bool unpaired_frames = false;      // frames_without_pair are in frames_used (AR only)
  size_t samples_ar = 0;
  size_t samples_agr = 0;
  double positive_share = 0;         // of AR samples with target > 0
  std::vector<ForestReport> forests;
  double extract_seconds = 0;
  double train_seconds = 0;          // all forest trainings (every mining round included)
  // With hard-negative mining: the first training's forests and each round.
  int hard_negatives_per_frame = 0;
  std::vector<ForestReport> forests_before_mining;
  std::vector<HardNegativeReport> mining;
};

// Whether a training box trains the geometry forests: tracked points inside
// and confidence >= min_confidence (the rule by which AGR+AR routes a box to
// AGR, RouteBox, with tau_gc = min_confidence). Low-confidence boxes train AR
// only.
bool TrainsGeometryForest(const BoxGeometry& geometry, double min_confidence);

// The samples of all frames, before training (exposed for tests and tools).
struct TrainingSet {
  RegressionData all;                // all box features, every sample
  std::vector<uint8_t> has_geometry; // per sample: TrainsGeometryForest (geometry, confidence >= agr_min_confidence)
  // Per used frame, only with hard_negatives.rounds > 0: the boxes mining may add.
  std::vector<HardNegativeCandidates> candidates;
  size_t frames_used = 0, frames_without_pair = 0, labelled_frames = 0, sequences = 0;
};
TrainingSet CollectTrainingSet(const std::vector<std::filesystem::path>& roots, const TrainOptions& options);

// Forests from a collected set.
ObstacleModel TrainFromSet(const TrainingSet& set, const TrainOptions& options, TrainSummary* summary);

// TrainFromSet, then options.hard_negatives.rounds rounds of mining
// (MineHardNegatives with the AGR+AR routing) and training again on the
// enlarged `set`; the last model, its info notes naming the setting.
// Without rounds, TrainFromSet.
ObstacleModel TrainWithHardNegatives(TrainingSet* set, const TrainOptions& options, TrainSummary* summary);

// CollectTrainingSet + TrainWithHardNegatives; `roots` are dataset roots (each with calibration.yaml).
ObstacleModel TrainObstacleModel(const std::vector<std::filesystem::path>& roots, const TrainOptions& options,
                                 TrainSummary* summary = nullptr);

// Human-readable summary: samples, OOB errors, the feature importance table.
void PrintTrainSummary(const TrainSummary& summary, std::ostream& out);

// `org train`: trains, saves the model to `output`, prints the summary to
// `out`. Returns the exit code.
int RunTrainImpl(const std::vector<std::filesystem::path>& roots, const std::filesystem::path& output,
                 const TrainOptions& options, std::ostream& out);

}  // namespace org::detect
