#pragma once

// `org detect` and `org bench`: running the detector over datasets and
// writing what people and robots read.
//
// org detect, per frame under OUT/<split>/<scene>/<seq>/:
//   <frame>_prob.png     16-bit probability map (value = p * 65535)
//   <frame>_mask.png     8-bit mask (255 = obstacle)
//   <frame>_overlay.png  the image with, where a label exists, true positives
//                        green, false positives red, false negatives blue (as
//                        the paper's figures); otherwise obstacles outlined
//   <frame>_proposals.csv  with --proposals: every proposal the detector
//                        scored, the relocalised ones included (header
//                        x,y,w,h,objectness; full-image pixels), best first
//                        by ProposalOrder
// and OUT/detections.jsonl: one JSON object per frame
//   {"root", "sequence", "frame", "index", "has_pair", "timings_ms": {...},
//    "obstacles": [{"box": [x, y, w, h], "score", "mean_probability", "area_px",
//                   "footprint_valid", "centre_base_m": [x, y], "distance_m",
//                   "bottom_edge_base_m": [[x, y], [x, y]],
//                   "footprint_base_m": [[x, y], ...]}]}
// (boxes in full-image pixels; footprints on the floor in the robot base
// frame, metres).

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "detect/detector.h"

namespace org::detect {

// The order, and the objectness column, of <frame>_proposals.csv.
//  - kDetectorScore: the detector's score of each box, its forest's
//    predicted IoU with an obstacle (the score the map is painted with).
//    The forests re-rank the EdgeBoxes pool (the proposals, and their mirror
//    splits, of detect/box_proposals.h) the way a second-stage proposal
//    scorer does: on a 1080p validation render the top 1000 by it hold a
//    box of IoU >= 0.7 with 70.9% of the obstacles, as many as the whole
//    pool, against 59.1% for the top 1000 by EdgeBoxes' objectness
//    (session 15). The relocalised boxes come in at a weight (ProposalsCsv).
//  - kEdgeBoxes: EdgeBoxes' objectness (the edge stage's own ranking).
enum class ProposalOrder { kDetectorScore, kEdgeBoxes };

// "detector" or "edgeboxes" (the --proposals-order values).
std::string ProposalOrderName(ProposalOrder order);
// Throws org::Error naming the value and the accepted ones.
ProposalOrder ParseProposalOrder(const std::string& name);

struct DetectRunOptions {
  std::filesystem::path model_path;   // *.orgmodel
  std::filesystem::path calib_path;   // empty: ROOT/calibration.yaml
  std::filesystem::path output_dir;
  std::string split;                  // "" = every split
  std::string variant = "AGR+AR";
  int working_width = 0;              // 0 = the model's
  int tracking_width = 0;             // 0 = the model's
  float mask_threshold = 0.515f;
  double min_travel_m = 0;            // 0 = the model's
  MapOverrides map;                   // the map's options (empty / < 0: the detector's defaults)
  bool write_images = true;           // prob/mask/overlay PNGs
  bool write_proposals = false;       // <frame>_proposals.csv
  ProposalOrder proposal_order = ProposalOrder::kDetectorScore;
  int relocalise = -1;                // best boxes side-moved (< 0: the detector's default; 0 = off)
  float proposal_nms = -1;            // ProposalOptions::beta (<= 0: detection's, DetectionProposalOptions)
  int max_frames = 0;                 // per sequence, 0 = all
  bool quiet = false;
  bool Check(std::string* why) const;
};

struct DetectRunSummary {
  size_t sequences = 0, frames = 0, frames_with_pair = 0, instances = 0;
  size_t labelled_frames = 0;
  long long tp = 0, fp = 0, fn = 0, floor_pixels = 0, obstacle_pixels = 0;  // at the mask threshold
  double mean_ms = 0, max_ms = 0;
  // The yaw refinement's corrections of the odometry's steps (rad): how far
  // the tracks turned the heading, a check of the base's odometry.
  size_t yaw_corrected = 0;
  double yaw_correction_abs_median = 0, yaw_correction_abs_max = 0;
  void Print(std::ostream& out) const;
};

DetectRunSummary RunDetectImpl(const std::vector<std::filesystem::path>& inputs, const DetectRunOptions& options);

// Overlay of a result on the image (see the file comment). `label` may be empty.
cv::Mat MakeOverlay(const cv::Mat& bgr, const FrameResult& result, const cv::Mat& label);

// The proposals of a result as CSV (see the file comment): the boxes that
// are proposals (not a caller's extra boxes), x,y,w,h in full-image pixels,
// clipped to the image of `full_size`, and the objectness `order` ranks by,
// in decreasing order (ties: the detector's order). The relocalised boxes
// (detect/box_relocalisation.h) are listed in the detector order only, at
// `relocalised_weight` times their score (the column holds that product):
// near copies of a box listed before them, they come after the distinct
// boxes of similar score. The edge stage never proposed them, so the
// EdgeBoxes order leaves them out.
std::string ProposalsCsv(const FrameResult& result, cv::Size full_size,
                         ProposalOrder order = ProposalOrder::kDetectorScore,
                         float relocalised_weight = RelocalisationOptions{}.rank_weight);

// JSON line of one frame's result.
std::string FrameResultJson(const FrameResult& result, const std::string& root, const std::string& sequence,
                            const std::string& frame, size_t index);

// org bench: times the detector on one frame pair (s earlier, t current),
// `repeats` times after one warm-up, and prints the median per stage, the
// total and the peak resident memory (getrusage ru_maxrss).
struct BenchResult {
  StageTimings median;
  double peak_rss_mb = 0;
  int repeats = 0;
  cv::Size image_size;
  cv::Size work_size;
  size_t proposals = 0, edge_points = 0;
  void Print(std::ostream& out) const;
};
BenchResult RunBenchImpl(const Detector& detector, const cv::Mat& bgr_s, const Rigid3& odom_from_base_s,
                         const cv::Mat& bgr_t, const Rigid3& odom_from_base_t, int repeats);

}  // namespace org::detect
