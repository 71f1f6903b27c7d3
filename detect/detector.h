#pragma once

// The obstacle detector of the paper (Xue et al., IJCV 2023), end to end:
//
//   image t --> edges --> edge points --> box proposals ----------+
//                 \--> far-floor proposals (the far floor's band at  |
//                      1.75 times the working scale, far_floor_proposals.h)
//                              |                                  |
//   image s (earlier frame, paired by travelled distance)         v
//        \-> forward-backward LK of the edge points --> the odometry step's
//            yaw refined from them (yaw_refinement.h) --> parallax vs. the
//            ground homography H (odometry + calibration, or external)
//            --> per-box homography error, deviation angle, parallax height, confidence
//   --> box features (+ floor position) --> forest scores (AGR when the box has geometry and
//   confidence >= tau_gc, else AR; the model's tau_gc, 0 for models trained
//   since session 11; then the side moves of the 50 best boxes, scored the
//   same way and listed among the boxes but never painted: relocalisation,
//   box_relocalisation.h; and so are the thin boxes, thin_boxes.h) -->
//   weight-decayed probability map (boxes
//   > 0.25, NMS 0.7, top 50) --> mask (map > threshold) --> obstacle
//   instances (8-connected) with their floor footprint in the base frame.
//
// Everything up to the features runs at a working resolution (the image
// resized to `working_width`); the map is upsampled to the full image size
// and boxes, instances and footprints are given in full-image pixels.
// Tracking may run finer (`tracking_width`): the pyramid is built from the
// input resized to that width, the edge points are scaled up to it and the
// correspondences and fb errors scaled back (TrackPointsAtScale), so the
// parallax and features stay in working pixels. The tracking size is capped
// at the input's size like the working size (WorkingSize): on 640-wide
// images a tracking width of 1280 tracks at 640.
//
// Usage, one frame at a time (the caller does the pairing):
//   Detector detector(options, calibration, model);
//   FrameContext prev = detector.Prepare(bgr_s, odom_from_base_s);
//   FrameContext cur = detector.Prepare(bgr_t, odom_from_base_t);
//   FrameResult r = detector.Process(cur, &prev);
// or a whole sequence with pairing done here: DetectSequence(). Analyze() +
// Score() split the work so one analysis can be scored by several variants
// (the evaluation's ablation table). Inputs are taken as given: robustness
// tests perturb odometry or blur images before calling.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/rigid3.h"
#include "detect/box_description.h"
#include "detect/box_features.h"
#include "detect/box_proposals.h"
#include "detect/box_relocalisation.h"
#include "detect/edge_map.h"
#include "detect/edge_points.h"
#include "detect/far_floor_proposals.h"
#include "detect/frame_pairing.h"
#include "detect/geometry_proposals.h"
#include "detect/obstacle_instances.h"
#include "detect/obstacle_model.h"
#include "detect/parallax.h"
#include "detect/point_tracker.h"
#include "detect/probability_map.h"
#include "detect/thin_boxes.h"
#include "detect/yaw_refinement.h"

namespace org::detect {

// Which forests score the boxes (the paper's ablation, Fig. 9 / Table 4).
enum class ScoringVariant {
  kAR,                     // appearance forest for every box
  kAGR,                    // AGR for every box with geometry, AR for the rest
  kAGRNoHomographyError,   // as kAGR with the forest trained without feature 17
  kAGRNoDeviationAngle,    // as kAGR with the forest trained without feature 18
  kAGRPlusAR,              // the paper's AGFM: AGR if geometry and confidence >= tau_gc, else AR
};
std::string ScoringVariantToString(ScoringVariant v);  // "AR", "AGR", ..., "AGR+AR"
ScoringVariant ScoringVariantFromString(const std::string& name);  // throws UsageError
// The forest a variant uses for boxes with (trusted) geometry.
std::string GeometryForestOf(ScoringVariant v);

// Which forest scores a box (reference_notes item 7): with kAGRPlusAR,
// AR when the frame has no partner, the box holds no tracked edge point or
// its confidence is below tau_gc, else AGR; kAGR and the ablations ignore the
// confidence; kAR always uses AR.
ScoredBy RouteBox(const BoxGeometry& geometry, bool has_pair, ScoringVariant variant, double tau_gc);

// Where the ground homography comes from.
enum class HomographySource {
  kOdometry,  // from the two odometry poses and the calibration bundle (formats.md s.4)
  kExternal,  // supplied by the caller per frame (e.g. feature matches + RANSAC)
};

// The size an image of `full_size` is resized to for the working width
// (`working_width` <= 0 or >= the image's width: the full size). Detection
// and edge training both use it, so the edge forest learns at the detector's
// scale.
cv::Size WorkingSize(cv::Size full_size, int working_width);

// The proposal options of detection: EdgeBoxes' (box_proposals.h) but NMS
// at beta 0.9 rather than 0.75. The forests re-rank the pool, so the boxes
// NMS at 0.75 removes (near copies of a better box, IoU 0.75-0.9) are the
// ones that fit an obstacle at IoU 0.7 where the better box misses it. On
// 1920x1080, 1280x720 and 640x360 validation renders (issue 14 note,
// session 16) 0.85 raised the obstacles with a box of IoU >= 0.7 among the
// first 1000 rows of the proposals by 0.4 to 2.6 points, with ITPR at FPR 2%
// the same or up to 0.9 points higher and MIFP up to 0.09 higher; on five
// renders (session 17, with the borders and the fused order) 0.9 raised
// them by -0.9 to +2.1 points (up on four), ITPR by 0 to +0.8. And tightened sides
// stay on the image border (ProposalOptions::tighten_to_border). Training
// keeps 0.75 and the old tightening (TrainingDetectorDefaults: the shipped
// forests were trained on that pool).
ProposalOptions DetectionProposalOptions();

struct DetectorOptions {
  int working_width = 640;       // px; the image is resized to this width (0 = full size)
  int tracking_width = 0;        // px; LK runs on the image resized to this width (0 = the working width;
                                 // at most the input's own width: no upsampling)
  EdgeOptions edges;
  EdgePointOptions points;
  ProposalOptions proposals = DetectionProposalOptions();
  int max_proposals = 3000;      // strongest proposals scored (0 = all)
  FarFloorOptions far_floor;     // finer proposals for the far floor's small obstacles (with a ground plane)
  PairingOptions pairing;
  TrackerOptions tracker;
  YawRefinementOptions yaw_refinement;  // the step's yaw from the tracks (odometry homography only)
  ParallaxOptions parallax;
  GeometryProposalOptions geometry_proposals;  // boxes from the points above the floor (paired frames)
  double confidence_threshold = 0.1;  // tau_gc: below it AR scores the box (the authors'; org train's 0)
  MapOptions map;                     // score > 0.25, NMS 0.7, top 50 (tau_b)
  RelocalisationOptions relocalisation;  // side moves of the 50 best boxes, scored after the pool
  ThinBoxOptions thin_boxes;             // wide boxes beyond the pool's aspect ratios, listed after the map
  InstanceOptions instances;          // mask threshold, minimum area
  ScoringVariant variant = ScoringVariant::kAGRPlusAR;
  HomographySource homography_source = HomographySource::kOdometry;
  // The appearance branch (proposals, far-floor proposals) and the geometry
  // branch (tracking, parallax, plane sweep) of a paired frame run at the
  // same time: both depend on the edges alone, and each leaves a core idle
  // part of the time (one core against two, org bench: proposals 46.8
  // against 33.4 ms, far-floor proposals 15.8 against 13.0, plane sweep
  // 14.2 against 9.6). The results are the same either way; false runs them
  // one after the other, so that each stage's time is its own (org bench
  // --sequential).
  bool concurrent_branches = true;
  bool Check(std::string* why) const;
  // Defaults with what the model records of its training (widths, pairing
  // distance, edges, proposal and tracker settings), and the reverse: the
  // trainer records these options in the model. A setting the model keeps
  // is added to both, here, in detector.cc.
  static DetectorOptions FromModel(const ObstacleModel& model);
  void RecordIn(ObstacleModelInfo* info) const;
};

// One frame prepared for pairing: resized image, pyramid, pose.
struct FrameContext {
  cv::Mat bgr;                  // working resolution
  cv::Mat gray;                 // working resolution
  TrackingImage tracking;       // at the tracking size (TrackingSize)
  Rigid3 odom_from_base;
  cv::Size full_size;           // the input image's size
  FarFloorBand far_floor;       // the far floor at a finer scale, if the input has one (empty: off, no ground plane)
};

// Which forest scored a box (kAGR: the variant's geometry forest).
// Stage timings of one frame (ms).
struct StageTimings {
  double prepare = 0, edges = 0, edge_points = 0, proposals = 0, far_floor = 0, tracking = 0, parallax = 0,
         plane_sweep = 0, features = 0, scoring = 0, relocalisation = 0, thin_boxes = 0, map = 0, instances = 0,
         total = 0;
};

// Everything before scoring: reusable by several scoring variants.
struct FrameAnalysis {
  cv::Size full_size, work_size;
  bool has_pair = false;        // geometry available
  int gamma = 1;                // travel direction
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();  // working undistorted px, t -> s
  Eigen::Matrix3d rotation_homography = Eigen::Matrix3d::Identity();  // K dR K^-1, the same pixels
  YawRefinement yaw;            // the correction applied to the odometry's step before the two above
  cv::Mat bgr;                  // the working image (the map's refinement reads its colours)
  EdgeMap edges;
  std::vector<EdgePoint> edge_points;
  std::vector<PointParallax> parallax;
  std::vector<ScoredBox> boxes; // features and geometry filled, score 0
  // The frame's objectness scorer and box describer, for boxes scored after
  // the pool (relocalisation); shared by copies of the analysis.
  std::shared_ptr<const EdgeBoxScorer> scorer;
  std::shared_ptr<const BoxDescriber> describer;
  // CV_32F, working size: plane_sweep.h's evidence that a pixel lies below
  // the floor (paired frames, odometry homography, map.plane_sweep on).
  cv::Mat below_floor_evidence;
  StageTimings timings;
};

struct FrameResult {
  cv::Mat probability;          // CV_32F, full image size, in [0, 1]
  cv::Mat mask;                 // CV_8U, full size, 255 = obstacle
  std::vector<ScoredBox> boxes; // every scored proposal (relocalised ones too), in decreasing score
  std::vector<ScoredBox> map_boxes;  // those kept for the map (after NMS, top tau_b)
  std::vector<ObstacleInstance> instances;
  bool has_pair = false;
  YawRefinement yaw;            // the analysis's correction of the odometry step's yaw
  StageTimings timings;
};

class Detector {
 public:
  // Throws org::Error (UsageError for bad options) when the options fail
  // Check(), the model lacks a forest the variant needs, or the calibration
  // is invalid. A model without any forest is accepted for Analyze() only
  // (what training does).
  Detector(DetectorOptions options, CalibrationBundle calibration, ObstacleModel model);

  const DetectorOptions& options() const { return options_; }
  const ObstacleModel& model() const { return model_; }
  const CalibrationBundle& calibration() const { return calibration_; }
  // The camera at the working resolution of an image of `full_size`.
  CameraModel WorkingCamera(cv::Size full_size) const;
  double WorkingScale(cv::Size full_size) const;
  // The size the tracking pyramid of an image of `full_size` is built at
  // (the working size unless options().tracking_width says otherwise).
  cv::Size TrackingSize(cv::Size full_size) const;

  FrameContext Prepare(const cv::Mat& bgr, const Rigid3& odom_from_base) const;

  // Features of every proposal of `current`, with geometry from `previous`
  // (nullptr: appearance only). With HomographySource::kExternal,
  // `external_homography` (full-size undistorted pixels, t -> s) must be
  // given whenever `previous` is; it is ignored with kOdometry.
  // `extra_work_boxes` (working pixels) are appended after the proposals,
  // each with the objectness of the proposal it overlaps most (training adds
  // the labelled instances' own boxes so); their ScoredBox::extra_index is set.
  FrameAnalysis Analyze(const FrameContext& current, const FrameContext* previous,
                        const Eigen::Matrix3d* external_homography = nullptr,
                        const std::vector<cv::Rect>* extra_work_boxes = nullptr) const;
  // Scores, map, mask and instances of an analysed frame.
  FrameResult Score(const FrameAnalysis& analysis, ScoringVariant variant) const;
  // The relocalised boxes of an analysed frame (detect/box_relocalisation.h):
  // the side moves of the best of `scored` (in decreasing score), described,
  // not yet scored; none when options().relocalisation.count is 0.
  std::vector<ScoredBox> Relocalise(const FrameAnalysis& analysis, const std::vector<ScoredBox>& scored) const;
  // The thin boxes of an analysed frame (detect/thin_boxes.h) that neither
  // `scored` nor `moves` holds already, described, not yet scored; none when
  // options().thin_boxes.count is 0.
  std::vector<ScoredBox> ThinBoxes(const FrameAnalysis& analysis, const std::vector<ScoredBox>& scored,
                                   const std::vector<ScoredBox>& moves) const;
  // Analyze + Score with options().variant.
  FrameResult Process(const FrameContext& current, const FrameContext* previous,
                      const Eigen::Matrix3d* external_homography = nullptr) const;

  // Every frame of a sequence, paired by options().pairing; `on_frame` gets
  // each result in frame order (results are not kept). Reports progress.
  void DetectSequence(const Sequence& sequence,
                      const std::function<void(size_t frame_index, const FrameResult&)>& on_frame,
                      bool quiet = false) const;

 private:
  // A far-floor box: working pixels with the working edges' objectness, and its finer full-image sides.
  using FarFloorBox = std::pair<BoxProposal, cv::Rect2f>;
  // Analyze's two branches (detector.cc says which members of `a` each writes).
  void AnalyzeAppearance(const FrameContext& current, const ProposalOptions& proposal_options, FrameAnalysis* a,
                         std::vector<BoxProposal>* proposals, std::vector<FarFloorBox>* far_floor) const;
  void AnalyzeGeometry(const FrameContext& current, const FrameContext& previous,
                       const Eigen::Matrix3d* external_homography, const CameraModel& camera,
                       FrameAnalysis* a) const;

  DetectorOptions options_;
  CalibrationBundle calibration_;
  ObstacleModel model_;
  std::unique_ptr<EdgeDetector> edge_detector_;
};

}  // namespace org::detect
