#pragma once

// Stage 3b: proposals for far, small obstacles, from a finer look at the
// band of the image where the far floor lies.
//
// Everything up to the features runs at the working width (640 px), so a
// wallet 3 m ahead in a 1920x1080 frame is 10 x 6 working px, a cable
// 35 x 5: the edges and EdgeBoxes' boxes lie on that grid, one working
// pixel off is 10-20% of such a box's IoU, and most small obstacles the
// proposals miss at IoU 0.7 have no box that good anywhere in the pool
// (issue 14 note, session 17). Where they stand follows from the
// calibration:
//
//   - the band: the floor points at forward distance far_distance (raised
//     by max_height, an obstacle standing there) and near_distance, across
//     the field of view, projected through the working camera; the band's
//     rows run from the highest of the first to the lowest of the second,
//     cut to the image;
//   - that band of the full-size input, with context_px more rows on each
//     side, is resized to `scale` times the working resolution (no more
//     than the input's own: a 640 px input has no finer look, and its band
//     is cut at the working scale, where the search below still pays: its
//     300 boxes are all small ones (150-5000 px at 1080p), sided on the
//     band's own gradient maxima, where the frame's 3000 cover every size
//     from 600 px on the learned edges: on the 640x360 validation render, top 1000 at box IoU 0.7 found 80.8% of the
//     obstacles (40.7% of the small ones) without it, 83.1% (55.6%) with
//     it; upsampling the band to 1.75 times instead gave 82.8% (51.9%),
//     issue 14 note, session 22);
//   - its edges (FarFloorEdges): by default the band's own grey-level
//     gradient maxima where the frame's learned working edges are, with
//     their strengths (GuidedFarFloorEdges): the learned edges say which
//     lines are an object's outline and not the floor's texture, the
//     band's gradient where exactly. The learned forest run on the band
//     itself finds about as many obstacles (validation renders, issue 14
//     note, session 18) but costs 50 ms at 1280 x 260 px, the guided edges
//     3 ms;
//   - EdgeBoxes (box_proposals.h) searches it for boxes between
//     min_box_area_1080p and max_box_area_1080p (areas of the frame at
//     that scale), on a coarser window grid (alpha), keeps and refines
//     max_boxes; a box touching a cut side of the band (one that is not
//     the image's border) is dropped: it holds part of an object only;
//   - the boxes are mapped back to working pixels (fractional: they keep
//     their finer sides) and to full-image pixels.
//
// The detector describes and scores them as any proposal, on the working
// image (their objectness is the working edge map's, the one the forests
// were trained with), and lists their finer sides in the proposals' output.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/ground_plane.h"
#include "detect/box_proposals.h"
#include "detect/edge_map.h"

namespace org::detect {

// The band's edges.
enum class FarFloorEdges {
  kDetector,  // the detector's own edge detector, run on the band
  kGuided,    // the band's grey-level gradient maxima where the working edges lie: their
              // places, the working edges' strengths (GuidedFarFloorEdges)
};

struct FarFloorOptions {
  bool enabled = true;
  FarFloorEdges edges = FarFloorEdges::kGuided;
  double near_distance = 2.0;  // m ahead of the camera's foot on the floor: the band's lowest floor row
  double far_distance = 4.5;   // m: the band's highest floor row...
  double max_height = 0.25;    // m: ...raised by an obstacle this tall standing there
  double scale = 1.75;         // the band's resolution over the working image's (at most the input's)
  int context_px = 8;          // rows (band pixels) of context above and below the band
  float min_box_area_1080p = 150.f;   // the search's least box area (px at 1920x1080)
  float max_box_area_1080p = 5000.f;  // and its largest
  int max_boxes = 300;     // kept, and refined (ProposalOptions::refine_top)
  // The search's window grid (ProposalOptions::alpha): coarser than the
  // frame's 0.65 (window IoU ~0.55 with its neighbours; positions every 0.29
  // of a window's size instead of 0.21), as the band's 1.9 million windows at
  // 0.65 cost 11 ms to screen and 0.55's 0.67 million 5 ms, the refinement
  // of the kept boxes finishing their sides (validation renders, issue 14
  // note, session 18).
  float alpha = 0.55f;
  // The upper halves of this many of the band's best boxes are proposed too
  // (ProposalOptions::mirror_splits, mirror_splits.h): a far cable and its
  // reflection are one thin blob, twice the cable's height. All 300 (100
  // found as many): on the validation renders, top 1000 at box IoU 0.7,
  // val-1080c 79.8% of the obstacles (57.9% of the small ones) -> 80.9%
  // (63.2%), val-640 83.1% (55.6%) -> 83.9% (59.3%), the other three
  // unchanged, none lost (issue 14 note, session 22). 0 = off.
  int mirror_splits = 300;
  bool Check(std::string* why) const;
};

// Command-line overrides of FarFloorOptions (org detect, eval, bench):
// empty / < 0 keep the option's value.
struct FarFloorOverrides {
  std::string mode;       // "on" or "off" (enabled)
  std::string edges;      // "guided" or "detector"
  double scale = -1;
  double near_distance = -1, far_distance = -1;
  int max_boxes = -1;
  // Applies the overrides; throws UsageError naming the flag when the
  // result fails FarFloorOptions::Check or the mode is neither.
  void ApplyTo(FarFloorOptions* options) const;
};

// The band's rows [start, end) in working pixels of a `work_size` image
// seen by `camera` (the working camera) above `ground`; empty (start ==
// end) when no floor in the distance range is seen.
cv::Range FarFloorRows(const CameraModel& camera, const GroundPlane& ground, cv::Size work_size,
                       const FarFloorOptions& options);

// The band cut from the full-size input and resized, with where it lies.
struct FarFloorBand {
  cv::Mat bgr;             // the band at its scale (empty: no band)
  cv::Rect full_rows;      // the rows of the full-size input it was cut from (full width)
  bool top_is_border = false, bottom_is_border = false;  // its first / last row is the image's
  double full_from_band_x = 1, full_from_band_y = 1;     // full-size px per band px
  bool empty() const { return bgr.empty(); }
};

// The band of `full_bgr` for working rows `rows` of a `work_size` image;
// empty when `rows` is. Its width is scale * the working width, capped at
// the input's: an input of the working width gives a band at the working
// scale (its rows of the input as they are).
FarFloorBand CutFarFloorBand(const cv::Mat& full_bgr, cv::Size work_size, cv::Range rows,
                             const FarFloorOptions& options);

// kGuided's edges of the band: the maxima along the normal of the band's
// grey-level gradient (Gaussian sigma 1 px, Sobel) where the soft strength
// of `work_edges` (EdgeMap::soft, the thin strength where it is empty;
// the frame's working edges, `work_from_full` its width over the input's),
// resampled onto the band's grid, is above min_guide; with that strength.
// Their orientation is the gradient's normal.
// The learned working edges say where an object's outline is, the band's
// gradient where exactly, at a few ms where a learned pass over the band
// costs more than the frame's.
EdgeMap GuidedFarFloorEdges(const FarFloorBand& band, const EdgeMap& work_edges, double work_from_full,
                            float min_guide = 0.05f);

// The options of the band's EdgeBoxes search: `base`'s, with the areas and
// box count above. Its image is the band, a part of a frame of
// `frame_area` px at the band's scale, and the search scales its areas by
// its own image's area, so they are scaled by frame_area over the band's.
ProposalOptions FarFloorSearchOptions(const ProposalOptions& base, const FarFloorOptions& options,
                                      cv::Size band_size, double frame_area);

// The band's proposals in full-image pixels, best first: the search on the
// band's edges, boxes touching a cut side dropped.
std::vector<cv::Rect2f> ProposeOnFarFloor(const FarFloorBand& band, const EdgeMap& band_edges,
                                          const ProposalOptions& search_options);

}  // namespace org::detect
