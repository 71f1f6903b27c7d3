#pragma once

// The trained obstacle model: the paper's appearance-geometry fusion model
// (AGFM) as named regression forests that score a box by its predicted IoU
// with an obstacle, plus the settings the training used.
//
//   "AGR"                       all 24 box features (appearance + geometry)
//   "AR"                        all but the parallax features 17, 18, 23
//   "AGR-no-homography-error"   all but the parallax's size 17, 23 (ablation, optional)
//   "AGR-no-deviation-angle"    all but feature 18 (ablation, optional)
// less the features the training left out (TrainOptions::excluded_features).
//
// Each forest records which of the box features (box_features.h) it reads,
// in order, so Predict() takes the full feature vector for every forest;
// models trained before the floor-position features 19..22 (or the parallax
// height 23) existed read only the indices they knew and load unchanged.
//
// File (`*.orgmodel`, little-endian binary, a few MB at most):
//   magic "ORGMODEL", uint32 version (1), uint32 length + YAML text of the
//   training info, uint32 forest count, then per forest: name (uint32 length
//   + bytes), uint32 feature count + uint8 feature indices, the forest
//   (regression_forest.h's compact form). Load() checks magic, version,
//   sizes and indices and throws org::FormatError naming the file.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "detect/box_features.h"
#include "detect/regression_forest.h"

namespace org::detect {

inline constexpr const char* kForestAGR = "AGR";
inline constexpr const char* kForestAR = "AR";
inline constexpr const char* kForestAGRNoHomographyError = "AGR-no-homography-error";
inline constexpr const char* kForestAGRNoDeviationAngle = "AGR-no-deviation-angle";
inline constexpr uint32_t kObstacleModelVersion = 1;

// Feature indices each named forest uses (throws org::Error on an unknown name).
std::vector<int> FeatureIndicesOf(const std::string& forest_name);

// What the model was trained with; the detector should run with the same
// working and tracking resolutions and pairing distance
// (DetectorOptions::FromModel).
struct ObstacleModelInfo {
  int working_width = 640;          // px; images were resized to this width
  int tracking_width = 0;           // px; LK ran at this width (0 = the working width; files without it: 0)
  double min_travel_m = 0.05;       // pairing distance used for training
  uint64_t seed = 1;
  size_t num_frames = 0;            // labelled frames with a pair that were used
  size_t num_samples_ar = 0;
  size_t num_samples_agr = 0;
  std::string created;              // ISO 8601 UTC
  std::string roots;                // training dataset roots, ';'-separated
  std::string notes;                // free text
  // The edges the forests were trained on (the detector must run the same):
  // "gradient" or "structured-forest"; for the latter the edge model file,
  // relative to the .orgmodel's folder unless absolute. Load() resolves it
  // to a path usable as it is.
  std::string edge_method = "gradient";
  std::string edge_model;
  // The proposals the forests were trained on: EdgeBoxes' kappa (files
  // without it: 1.7, what every model before session 6 used).
  float proposal_kappa = 1.7f;
  // ProposalOptions::refine_at_least_max_boxes and refine_best_direction
  // (files without them: false, the proposals before issue 14/15).
  bool proposal_refine_at_least_max_boxes = false;
  bool proposal_refine_best_direction = false;
  // ProposalOptions::mirror_splits (files without it: 0, none).
  int proposal_mirror_splits = 0;
  // ProposalOptions::large_boxes and large_min_side (files without them: 0, none).
  int proposal_large_boxes = 0;
  float proposal_large_min_side = 0.15f;
  // TrackerOptions::start_at_floor_prediction of the training (false for
  // models written before it existed: they were trained without it).
  bool tracker_starts_at_floor_prediction = false;
  // TrackerOptions::retry_from_x_fb_px of the training (0 in older files).
  float tracker_retry_from_x_fb_px = 0.f;
  // TrackerOptions::max_points of the training (3000 in older files, the
  // only value there was).
  int tracker_max_points = 3000;
  // YawRefinementOptions::enabled of the training (false in older files:
  // they were trained on the odometry's yaw as it came).
  bool yaw_refinement = false;
  // GeometryProposalOptions::enabled of the training (false in older files:
  // their forests never saw such boxes).
  bool geometry_proposals = false;
  // DetectorOptions::confidence_threshold, tau_gc: AGR+AR routes the boxes
  // whose confidence is below it to AR (0.1, the authors', in older files).
  double confidence_threshold = 0.1;
  // TrainOptions::agr_min_confidence: the AGR forest learnt from the boxes
  // whose confidence reaches it (older files: 0.1, the same cut as the
  // routing).
  double agr_min_confidence = 0.1;
  // ParallaxOptions::max_epipolar_residual (older files: 0, off).
  float max_epipolar_residual = 0.f;
};

struct NamedForest {
  std::vector<int> feature_indices;  // into the box features (box_features.h)
  RegressionForest forest;
  ForestSummary summary;             // training summary (not saved, except oob_mse)
};

class ObstacleModel {
 public:
  ObstacleModelInfo info;

  void SetForest(const std::string& name, NamedForest forest);
  bool Has(const std::string& name) const { return forests_.count(name) > 0; }
  // Throws org::Error naming the forest and the ones the model has.
  const NamedForest& Forest(const std::string& name) const;
  std::vector<std::string> ForestNames() const;
  // Whether some forest reads a box feature in [first, last].
  bool ReadsFeatures(int first, int last) const;

  // The forest's score for a box from its full feature vector.
  float Predict(const std::string& name, const BoxFeatureVector& features) const;

  void Save(const std::filesystem::path& path) const;  // atomic write
  static ObstacleModel Load(const std::filesystem::path& path);
  std::string Serialize() const;
  static ObstacleModel Deserialize(const std::string& bytes, const std::string& source);

 private:
  std::map<std::string, NamedForest> forests_;
};

}  // namespace org::detect
