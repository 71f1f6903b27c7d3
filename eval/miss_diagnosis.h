#pragma once

// Where the detector loses ground-truth obstacles and where its false alarms
// come from (`org eval --diagnose`): the accuracy gap to the paper, measured
// stage by stage on a labelled split.
//
// Per GT instance (8-connected component of label >= 2) of every frame:
//   best_proposal_iou  max over the proposals of the pixel IoU
//                      |box & instance| / |box | instance| (the training target);
//   best_possible_iou  the same max over every box (the target's ceiling): the
//                      best box lies inside the instance's bounding box
//                      (clipping to it only removes non-instance pixels), so
//                      its sub-boxes are searched, with integral images; on a
//                      grid of max(1, ceil(side / 48)) px for large instances
//                      (then a lower bound);
//   best_score         max forest score of the proposals with IoU >= good_iou;
//   best_box_iou       max over the proposals of the box IoU with the
//                      instance's bounding box (the default training target,
//                      which a thin shape can reach);
//   best_box_score     max forest score of the proposals with box IoU >=
//                      good_iou (-1: none), so that a missed thin shape
//                      shows whether the forest or the map lost it;
//   in_map             a box kept for the map (score > 0.25, NMS, top tau_b)
//                      has IoU >= good_iou with it;
//   fill               area / bounding-box area: a thin or sparse shape
//                      (cable, stool legs) cannot reach a high IoU with
//                      any box, so "no proposal" there is the target's limit;
//   map_median         the median of the probability map over its pixels: the
//                      instance counts as found at threshold t iff more than
//                      half of its pixels exceed t, i.e. (up to ties) iff
//                      map_median > t.
// At the operating threshold t a missed instance gets the first cause of:
//   kNoBoxFits     no box at all reaches IoU good_iou (a thin or curved
//                  shape: cables, whose fill is ~0.2);
//   kNoProposal    no proposal with IoU >= good_iou (proposal recall);
//   kLowScore      such proposals exist, none scored above the map's min score;
//   kNotInMap      one scored above it but NMS / top tau_b dropped all of them;
//   kBelowThreshold  a good box is in the map, yet the map's median over the
//                  instance is <= t (the map spreads it or other boxes
//                  outweigh it after the division by the maximum).
// Per false blob at t (8-connected blob of map > t on labelled pixels with
// < 50% of it on obstacles), its area and where it is:
//   kHalo    it touches an obstacle grown by halo_px (over-spread boxes,
//            reflections under the obstacle);
//   kWall    it touches unlabelled pixels (label 0: walls, furniture) grown
//            by wall_px (wall bottoms, skirting);
//   kFloor   elsewhere on the floor (texture, seams, isolated reflections).
// The maps are kept (16-bit, per frame) until Finish(t) because t is only
// known once every frame is in.

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "detect/detector.h"
#include "eval/obstacle_types.h"

namespace org::eval {

struct DiagnosisOptions {
  double good_iou = 0.5;   // a proposal "covers" an instance at this pixel IoU
  int halo_px = 8;         // false blob near an obstacle: within this many px
  int wall_px = 3;         // false blob at a wall: within this many px of label 0
  bool Check(std::string* why) const;
};

enum class MissCause { kFound, kNoBoxFits, kNoProposal, kLowScore, kNotInMap, kBelowThreshold };
enum class BlobPlace { kHalo, kWall, kFloor };
std::string MissCauseToString(MissCause c);   // "found", "no box fits", "no proposal", ...
std::string BlobPlaceToString(BlobPlace p);   // "near obstacle", "at wall", "floor"

struct InstanceRecord {
  size_t frame = 0;
  int area_px = 0;            // label pixels
  cv::Rect box;
  float fill = 0;             // area / its bounding box's area (thin cables and stool legs: low)
  double best_proposal_iou = 0;
  double best_possible_iou = 0;  // of any box (see above)
  float best_score = -1;      // -1: no proposal with IoU >= good_iou
  double best_box_iou = 0;    // box IoU with the instance's bounding box
  float best_box_score = -1;  // -1: no proposal with box IoU >= good_iou
  bool good_box_has_geometry = false;  // the best-scored good box had geometry
  bool in_map = false;
  float map_median = 0;
  std::string type;           // its obstacle type (obstacle_types.h); "" where the root names none
};

struct BlobRecord {
  size_t frame = 0;
  int area_px = 0;
  cv::Rect box;
  BlobPlace place = BlobPlace::kFloor;
};

struct DiagnosisSummary {
  double threshold = 0;
  size_t frames = 0;
  std::vector<std::string> frame_names;    // per frame index ("" where not given)
  std::vector<InstanceRecord> instances;
  std::vector<MissCause> causes;           // per instance
  std::vector<BlobRecord> false_blobs;
  std::string FrameName(size_t frame) const;  // "" where not given
  nlohmann::json ToJson() const;
  // Small tables: misses by cause and size, by cause and obstacle type
  // (when the instances have types), false blobs by place.
  std::string Table() const;
};

class MissDiagnosis {
 public:
  explicit MissDiagnosis(DiagnosisOptions options = {}, float map_min_score = 0.25f);
  // One scored frame: `result` from Detector::Score, `label` at the map's
  // size; `name` (optional) names the frame in the JSON (its image's stem);
  // `types` (optional) gives each instance the type of its majority label
  // value.
  void AddFrame(const detect::FrameResult& result, const cv::Mat& label, const std::string& name = "",
                const LabelTypes* types = nullptr);
  // Causes and false blobs at the operating threshold.
  DiagnosisSummary Finish(double threshold) const;
  size_t frames() const { return maps_.size(); }

 private:
  DiagnosisOptions options_;
  float map_min_score_;
  std::vector<InstanceRecord> instances_;
  std::vector<cv::Mat> maps_;    // CV_16U, map * 65535
  std::vector<cv::Mat> labels_;
  std::vector<std::string> names_;
};

// The best pixel IoU of any box with the instance `mask` (CV_8U, != 0 on it)
// whose bounding box is `box` (see best_possible_iou above).
double BestPossibleBoxIoU(const cv::Mat& mask, const cv::Rect& box);

// The size bin of an instance (label px): "<300", "300-1k", "1k-4k", ">=4k".
int SizeBin(int area_px);
extern const std::array<const char*, 4> kSizeBinNames;

}  // namespace org::eval
