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
//                        by ProposalOrder (detect/proposal_ranking.h)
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
#include "detect/proposal_ranking.h"

namespace org::detect {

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
  ProposalOrder proposal_order = ProposalOrder::kFused;
  int relocalise = -1;                // best boxes side-moved (< 0: the detector's default; 0 = off)
  int trims = -1;                     // best boxes edge-trimmed (< 0: the detector's default; 0 = off)
  int thin_boxes = -1;                // thin boxes kept (< 0: the detector's default; 0 = off)
  float proposal_nms = -1;            // ProposalOptions::beta (<= 0: detection's, DetectionProposalOptions)
  FarFloorOverrides far_floor;        // the far-floor proposals' options (empty / < 0: the detector's)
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
// are proposals (not a caller's extra boxes) in the order of `ranking`
// (detect/proposal_ranking.h), x,y,w,h in full-image pixels, clipped to the
// image of `full_size`, and the order's value as the objectness column.
std::string ProposalsCsv(const FrameResult& result, cv::Size full_size, const ProposalRankingOptions& ranking = {});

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
  bool concurrent_branches = true;  // DetectorOptions::concurrent_branches: the stage times overlap
  void Print(std::ostream& out) const;
};
BenchResult RunBenchImpl(const Detector& detector, const cv::Mat& bgr_s, const Rigid3& odom_from_base_s,
                         const cv::Mat& bgr_t, const Rigid3& odom_from_base_t, int repeats);

}  // namespace org::detect
