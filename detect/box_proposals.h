#pragma once

// Stage 3: box proposals scored by an EdgeBoxes-style objectness (Zitnick and
// Dollar 2014): edge pixels are grouped, each group's affinity to its
// neighbours computed from orientations, and a box scores the edge magnitude
// wholly inside it, minus groups straddling its boundary, normalised by its
// perimeter^kappa. Parameters of reference_notes, pipeline item 2, with
// areas given at 1920x1080 and scaled to the working image size.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/edge_map.h"

namespace org::detect {

struct BoxProposal {
  cv::Rect2f box;          // working-resolution pixels, x, y, width, height
  float objectness = 0.f;  // the EdgeBoxes score
};

struct ProposalOptions {
  float alpha = 0.65f;     // step size of the sliding window search
  float beta = 0.75f;      // NMS threshold
  float eta = 1.0f;        // adaptation rate for NMS threshold
  float min_score = 0.01f;
  int max_boxes = 10000;
  float edge_min_mag = 0.1f;
  float edge_merge_thr = 0.5f;
  float cluster_min_mag = 0.5f;
  float max_aspect_ratio = 6.f;
  // The least aspect ratio (the longer side over the shorter) of a box; the
  // windows searched reach below it by half a step of the grid's, which a
  // refinement can cross. 1 = every box (the thin-box search's: thin_boxes.h).
  float min_aspect_ratio = 1.f;
  bool wide_only = false;  // only boxes at least as wide as tall (and windows wider than tall)
  float min_box_area_1080p = 600.f;  // px at 1920x1080, scaled by the image area
  // At most this area (px at 1920x1080, scaled likewise; 0 = no limit):
  // windows larger than it by more than a refinement can shrink them are not
  // searched (the far-floor search, far_floor_proposals.h, wants only small boxes).
  float max_box_area_1080p = 0.f;
  float gamma = 2.f;       // affinity sensitivity
  float kappa = 1.7f;      // box size normalisation
  // Refinement: the original stops when both steps are <= 2 px (about +-4 px
  // at the end); true goes on down to 1 px steps, for tighter boxes.
  bool fine_refinement = true;
  // Only the refine_top best windows are refined (0 = all, as the original;
  // refining tens of thousands of windows is what makes it slow).
  int refine_top = 1000;
  // Refine at least max_boxes windows (RefineCount): with refine_top 1000
  // and the detector's 3000 boxes, two thirds of what comes back are
  // unrefined grid windows, whose sides lie up to a tenth of the box size
  // off. Near an object with long straight sides (a cube: a few strong
  // groups chained at affinity ~1, continued by its mirror image or a
  // floor line) a window whose side crosses the outline loses the whole
  // chain, so these windows rank below refine_top and the object's box is
  // never formed, though it would score in the top 1000 (issue 14/15 note:
  // on the validation render 80 of the 442 obstacles had a box of IoU >=
  // 0.7 scoring in the top 1000 and no proposal overlapping it > 0.75).
  // About 3x the refinement time at 3000 boxes; false is the behaviour
  // before (the models record which one they were trained with).
  bool refine_at_least_max_boxes = false;
  // Refinement moves each side to the better of its two trial positions
  // (out and in by the step), not to the first that raises the score (out
  // first, as the original): a window holding a large object with some
  // floor around it otherwise grows into the floor texture (a higher score
  // than the window's, lower than the object's own box) and stays there.
  // Up to one more score per trial; false is the behaviour before (the
  // models record which one they were trained with).
  bool refine_best_direction = false;
  // Screen most windows against the estimated score of the last box that
  // can matter instead of min_score (same result, see EdgeBoxScorer;
  // false screens every window at min_score, for tests and comparisons).
  bool rank_pruning = true;
  // Tighten each box to the edges it scores: its sides move inward to the
  // bounding box of the edge groups lying wholly inside its interior (the
  // ones that can count), keeping its objectness. The objectness is highest
  // for sides a pixel or two outside an object's edges (groups touching a
  // side weigh 0), so an untightened box is ~2 px too large on every side:
  // at the working size that costs a 20x10 px wallet half its pixel IoU. On
  // the validation render (issue 4 note, session 4) it raised the obstacles
  // with a proposal at pixel IoU >= 0.5 from 43% to 52% (wallets 74% to 94%).
  // Done after NMS (the boxes NMS keeps, hence rank pruning, are unchanged),
  // followed by a second NMS of the tightened boxes; a box whose tightened
  // form breaks the size limits stays as it was.
  bool tighten = true;
  // Then each side moves this many px further in (when the box stays within
  // the limits): the thin edges of a narrow object lie just outside it (the
  // coarse scales' gradient peaks move outward, and NMS keeps one of the two
  // pixels at a step). 1 px raised the validation obstacles with a proposal
  // at pixel IoU >= 0.7 from 12% to 17% (wallets 32% to 47%), but a model
  // retrained with it found fewer of them (ITPR 14.4% against 17.4% at 0,
  // within noise), so it is off.
  int tighten_inset_px = 0;
  // Edge groups leave out the image's one-pixel border (edge_groups.h), so
  // a box side on the border tightens to the pixel next to it even when the
  // box's groups reach that pixel: an object cut by the image then loses a
  // working pixel, 3 px at 1920x1080. true keeps such a side on the border.
  // Detection's (DetectionProposalOptions); false, the behaviour the shipped
  // forests were trained with, stays training's.
  bool tighten_to_border = false;
  // Mirror splits (detect/mirror_splits.h): the upper part of each of this
  // many best boxes is proposed too, for an obstacle that EdgeBoxes sees
  // together with its reflection as one object; they come on top of
  // max_boxes. 0 = off (the models record the value they were trained with).
  int mirror_splits = 0;
  // Large boxes: EdgeBoxes' objectness falls with a box's size (the edge
  // magnitude inside over perimeter^kappa), so an object of flat faces, whose
  // only edges are its outline, ranks below thousands of small textured
  // windows: on the main protocol's test render a 100 x 100 px cube's box
  // (IoU 0.95) came at rank 5400 of the search, far below max_boxes. A
  // second search among the windows whose sides are at least
  // large_min_side of the image's shorter side keeps its large_boxes best
  // boxes too (those not overlapping a proposal at IoU >= beta), on top of
  // max_boxes. 0 = off (the models record the value they were trained with).
  int large_boxes = 0;
  float large_min_side = 0.15f;  // share of the image's shorter side
  bool Check(std::string* why) const;
};

// Proposals in decreasing objectness (with large_boxes > 0 the large-box
// search's among them, with mirror_splits > 0 the upper halves of
// detect/mirror_splits.h).
std::vector<BoxProposal> ProposeBoxes(const EdgeMap& edges, const ProposalOptions& options = {});

// The number of best windows refined: refine_top, at least max_boxes with
// refine_at_least_max_boxes; 0 = all.
int RefineCount(const ProposalOptions& options);

// min_box_area_1080p scaled to an image of `image_size` (px).
float MinBoxArea(const ProposalOptions& options, cv::Size image_size);
// max_box_area_1080p scaled likewise; infinity when it is 0.
float MaxBoxArea(const ProposalOptions& options, cv::Size image_size);

// The options of the large-box search (ProposalOptions::large_boxes) in an
// image of `image_size`: its least box area is (large_min_side times the
// shorter side)^2, its max_boxes large_boxes, no mirror splits.
ProposalOptions LargeBoxSearchOptions(const ProposalOptions& options, cv::Size image_size);

// Whether a width x height px box meets the size limits: min_area <= area
// <= max_area (MinBoxArea, MaxBoxArea) and aspect ratio <= max_aspect_ratio.
bool WithinSizeLimits(float width, float height, const ProposalOptions& options, float min_area,
                      float max_area = std::numeric_limits<float>::infinity());

struct ProposalStats {
  size_t candidates = 0;  // sliding-window boxes looked at (twice when retried)
  size_t bounded = 0;     // of them with O(1) upper bounds >= their threshold (searched)
  size_t scored = 0;      // windows with objectness >= threshold (best refine_top refined)
  size_t kept = 0;        // after size limits and NMS (and tightening)
  int groups = 0;         // edge groups
  float threshold = 0;    // the screening threshold T of rank pruning (min_score without)
  bool retried = false;   // T was too high: the windows were screened again at min_score
  // Wall time of the phases: windows (bounds and scores), refinement, NMS.
  double screen_ms = 0, refine_ms = 0, nms_ms = 0;
  double tighten_ms = 0;  // tightening and the second NMS (ProposalOptions::tighten)
  size_t large_added = 0; // boxes the large-box search added (ProposalOptions::large_boxes)
};

// The scorer behind ProposeBoxes, for callers that also need the objectness
// of boxes of their own (e.g. an obstacle's bounding box as a training
// sample). Building it groups the edges and prepares the integral images
// (a few ms); Score() and Propose() are const and thread safe.
//
// Search (EdgeBoxes section 3.3): box sizes from sqrt(min area) up in steps
// of sqrt(1/alpha), aspect ratios (1+alpha)/(2 alpha) apart up to
// max_aspect_ratio, positions (1-alpha)/(1+alpha) of the box size apart, so
// that neighbouring windows overlap by IoU ~ alpha; every window scoring at
// least min_score (or the RefineCount best of them) is refined by coordinate
// descent on its sides, then greedy NMS at IoU beta keeps at most max_boxes;
// with `tighten`, each kept box is then shrunk to the bounding box of the
// groups wholly inside its interior (read off the row and column runs,
// stopping at the first row / column holding one), its score unchanged, and
// NMS runs once more on the tightened boxes (so a few fewer than max_boxes
// may come back).
//
// Speed, with the same result as scoring every window exactly:
//  - bounds: the groups cut by a window's sides have weight 0 and, groups
//    being 8-connected, every other group inside lies in the window's
//    interior, so the score is at most the magnitude of the groups whose
//    bounding box lies in the interior, minus the centre's edge magnitude:
//    O(1) relaxations of it from integral images (groups by representative
//    pixel, by each corner of their bounding box) reject most windows;
//    then the cut groups are listed side by side (subtracting them is that
//    bound exactly), and the best-path search over the group affinities
//    (the costly part) visits groups in decreasing weight, so the bound
//    keeps falling and the search stops once it is below the threshold;
//  - rank pruning: only windows that can be among the refine_top refined or
//    among the boxes NMS looks at before it has max_boxes matter (~3500
//    windows for 3000 boxes at 640 x 360). One task in 8 is screened at
//    min_score; from it T = the estimated score of the k-th window, k = 1.3
//    max(max_boxes, refine_top), and the others are screened at T. When at
//    least refine_top windows reach T and NMS fills max_boxes, the windows
//    below T could not have changed anything (they come after every box
//    NMS looked at); otherwise the rest is screened again at the estimate
//    for 2.6 k, then at min_score (ProposalStats::retried);
//  - refinement moves are scored with the current score as threshold.
// Callers that need few boxes should set max_boxes (the detector sets it to
// its max_proposals). Parallel over windows.
class EdgeBoxScorer {
 public:
  EdgeBoxScorer(const EdgeMap& edges, const ProposalOptions& options = {});
  ~EdgeBoxScorer();
  // Objectness of one box (rounded to whole pixels, clamped to the image);
  // 0 below min_score.
  float Score(const cv::Rect2f& box) const;
  // The same objectness when it is >= keep_at_least, else 0, stopping at
  // the first bound below it (what screening and refinement do).
  float Score(const cv::Rect2f& box, float keep_at_least) const;
  // Score(box) of each box, in parallel, with one scratch per task (scoring
  // boxes one by one allocates it per call).
  std::vector<float> Score(const std::vector<cv::Rect2f>& boxes) const;
  std::vector<BoxProposal> Propose(ProposalStats* stats = nullptr) const;
  int GroupCount() const;

  struct State;    // implementation detail
  struct Scratch;  // implementation detail

  // One search (screening, refinement, NMS, tightening) with `o`'s window
  // grid, size limits and box count, on the edge groups built with the
  // scorer's own options: Propose() runs it with those, then for the large
  // boxes; the thin-box search (thin_boxes.h) with its own.
  std::vector<BoxProposal> Search(const ProposalOptions& o, ProposalStats* stats = nullptr) const;

 private:
  ProposalOptions options_;
  std::shared_ptr<State> state_;
};

}  // namespace org::detect
