#pragma once

// Stage 9: the weight-decayed obstacle probability map (the paper's eq. 9,
// Fig. 6; reference_notes item 9). Boxes scoring above `min_score` are
// reduced by greedy NMS at IoU `nms_iou` and the `top_boxes` best kept
// (by default also skipping boxes crowded by two kept ones: `crowd_limit`,
// not in the paper). In decreasing score, each kept box b adds F(b) / k to
// every pixel p it covers, where k is b's rank among the kept boxes
// covering p (1 for the best):
//   S(p) = sum_k F(b_k) / k.
// The paper then divides the map by its maximum (all zero if no box is
// kept), so a frame without obstacles still shows a blob at 1.0. Variants
// for the ablation (MapNormalisation):
//   kFrameMaximum    S / max_p S                    (the paper)
//   kFlooredMaximum  S / max(max_p S, c)            (the default, c = normalisation_floor)
//   kNone            min(S, 1)                      (absolute scores, clamped)
//   kWeightedMean    S / sum_k 1/k                  (in [0, 1]; one box: its score)
// and the score cut `min_score` (the paper's 0.25; 0 keeps every box above 0).
// The floored maximum divides a frame by its maximum only where that is
// above c: a frame whose best obstacle piles up more than c (a few boxes of
// high predicted IoU) is normalised as the paper's, one whose boxes all
// score low is not blown up to 1, and neither is a weak obstacle next to a
// strong one pushed below the threshold more than its scores say.
// With a refinement (map_refinement.h) each box paints a per-pixel weight
// w_b(p) in [0, 1] instead of 1: S(p) = sum_k F(b_k) w_{b_k}(p) / k. The
// detector then removes blobs smaller than `min_blob_share` of the map at
// every threshold (area_opening.h) and, for the paper's map, divides by the
// maximum again.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/map_refinement.h"
#include "detect/plane_sweep.h"

namespace org::detect {

enum class MapNormalisation { kFrameMaximum, kNone, kWeightedMean, kFlooredMaximum };
// "paper", "unnormalised", "weighted-mean", "floored-maximum".
std::string MapNormalisationToString(MapNormalisation n);
MapNormalisation MapNormalisationFromString(const std::string& name);  // throws UsageError

struct MapOptions {
  float min_score = 0.25f;  // boxes at or below are dropped (0: none above 0)
  float nms_iou = 0.7f;     // greedy NMS: a box overlapping a better kept one more than this is dropped
  int top_boxes = 50;       // tau_b
  // Crowd limit (not in the paper; 0 = off): a box that overlaps at least
  // `crowd_limit` kept boxes at IoU > `crowd_iou` is skipped and takes no
  // place among the top_boxes. NMS at 0.7 leaves a dozen boxes on every
  // strong obstacle, most of them parts of it, and in a frame with three
  // such obstacles they fill tau_b, so a weaker obstacle's boxes (a
  // cable's at 0.4) never reach the map. Chosen on validation renders
  // (issue 15 note, session 14): against no limit (71.6 / 73.5 / 55.8 /
  // 76.9% AGR+AR ITPR on four renders), a limit of 2 gave 74.1 / 74.4 /
  // 60.8 / 82.4% for 0.15-0.18 more false blobs per frame; 4 gave 72.1 /
  // 73.5 / 57.6 / 82.4; IoU 0.3 / 0.5 instead of 0.4 gave more false blobs /
  // less gain.
  int crowd_limit = 2;
  float crowd_iou = 0.4f;
  // Chosen on validation renders (issue 15 note, session 13): against the
  // paper's division by the frame's maximum, c = 1.5 gave AGR+AR ITPR 71.6 /
  // 73.5 / 55.8 / 76.9% on four renders (the paper's 71.6 / 72.0 / 47.9 /
  // 78.0%), c = 0.6 / 1 / 2.5 gave 71.6 / 71.6 / 70.3 on the first and 47.0 /
  // 52.1 / 53.9 on the third.
  MapNormalisation normalisation = MapNormalisation::kFlooredMaximum;
  float normalisation_floor = 1.5f;  // c of kFlooredMaximum (> 0)
  MapRefinementOptions refinement;  // default colour; kNone: whole boxes (the paper's)
  // The map's area opening (area_opening.h): blobs smaller than this share
  // of the map's pixels (3e-4: 69 px at 640 x 360) are removed at every
  // threshold (0 = off, the paper's). Chosen on a validation render (issue
  // 15 note): with the colour refinement 1e-4 / 3e-4 / 1e-3 gave ITPR 66.9 /
  // 66.9 / 63.1% and MIFP 1.20 / 1.07 / 0.92 against 67.1% and 1.51 without.
  double min_blob_share = 3e-4;
  // With the colour (or tight-box) refinement on a paired frame, each box's
  // weights times 1 - e, e the evidence that the pixel lies below the floor
  // (plane_sweep.h): the box of an obstacle no longer paints its mirror
  // image where that has texture.
  PlaneSweepOptions plane_sweep;
  bool Check(std::string* why) const;
};

// Overrides of the detector's map options from a command line (`org detect`,
// `org eval`, `org bench`): an empty string or a negative number keeps the
// default.
struct MapOverrides {
  std::string refine;          // "none", "colour" or "tight-box" (map_refinement.h)
  double min_blob = -1;        // MapOptions::min_blob_share (0 = off; < 0.1)
  double refine_gamma = -1;    // MapRefinementOptions::gamma
  double refine_min_weight = -1;
  double refine_smoothing = -1;
  std::string plane_sweep;     // "on" or "off" (MapOptions::plane_sweep.enabled)
  std::string normalisation;   // MapNormalisationToString's names
  double normalisation_floor = -1;  // MapOptions::normalisation_floor (> 0)
  int crowd_limit = -1;        // MapOptions::crowd_limit (0 = off; < 0 keeps the default)
  bool Check(std::string* why) const;  // names the bad option
  void ApplyTo(MapOptions* map) const;  // throws UsageError for an unknown refinement
};

struct MapBox {
  cv::Rect box;      // pixels of the map's grid
  float score = 0;
};

double BoxIoU(const cv::Rect2f& a, const cv::Rect2f& b);

// Indices of the boxes kept (score > min_score, NMS, crowd limit, top_boxes),
// best first.
std::vector<size_t> SelectMapBoxes(const std::vector<MapBox>& boxes, const MapOptions& options);

// The map (CV_32F, `size`, values in [0, 1]) from the kept boxes (already
// selected, in decreasing score), normalised as `normalisation` says
// (`floor`: c of kFlooredMaximum).
// `weights` (optional, one per kept box): CV_32F of the box clipped to the
// map, the share of the box's score each pixel gets (BoxColourContrast).
cv::Mat WeightDecayedMap(const std::vector<MapBox>& kept, cv::Size size,
                         MapNormalisation normalisation = MapNormalisation::kFrameMaximum,
                         const std::vector<cv::Mat>* weights = nullptr, float floor = 1.5f);

// The detector's map: WeightDecayedMap with `options.normalisation` (and
// its floor), then
// the area opening of `options.min_blob_share` of the map's pixels
// (area_opening.h) and, for the frame maximum, the division by the maximum
// again (a peak narrower than the area is flattened).
cv::Mat ObstacleMap(const std::vector<MapBox>& kept, cv::Size size, const MapOptions& options,
                    const std::vector<cv::Mat>* weights = nullptr);

}  // namespace org::detect
