#pragma once

// Relocalisation: side moves, share moves and edge trims of the best-scored
// boxes, scored after the pool.
//
// EdgeBoxes puts a box's sides on the working pixels whose edges it scores,
// so every proposal lies on the working grid (3 px at 1920x1080 seen at 640)
// and often a pixel or two off the obstacle's own extent: the outline's edge
// pixel on the background side, or a reflection's or shadow's rim below the
// contact line. For a small obstacle one working pixel a side is the
// difference between a match and a miss at IoU 0.7: a 12 x 8 px box grown
// by one pixel on every side has IoU 96 / 140 = 0.69 with it. So once the
// forests have scored the pool, each of the `count` best boxes gets its
// eight side moves (one side in or out by `step_px` working pixels, the
// others fixed), and those not in the pool already are described and scored
// like any box (the same features, forests and routing).
//
// They are near copies of boxes that are listed already, so the proposals
// CSV lists them at `rank_weight` times their score (after the distinct
// boxes of similar score), and they are not painted into the map (its boxes
// and so the mask and instances are those of the pool). On two 1920x1080
// validation renders (issue 14 note, session 16) the moves of the 50 best
// boxes, listed at 0.3 times their score, raised the obstacles with a box of
// IoU >= 0.7 among the first 1000 rows from 72.7% to 77.7% and from 82.0% to
// 83.7%, the small ones (< 1000 px) from 12.5% to 31.2% and 36.4% to 45.5%.
//
// Share moves. A box can also be off by a share of its size, not a pixel:
// on a glossy floor the outline of an obstacle runs on into its mirror
// image or its shadow below the contact line, and EdgeBoxes' best box then
// reaches down into them (a cable on the floor, a stool's legs: the best
// box 1.3-2 times the obstacle's height, box IoU 0.4-0.6); a box can also
// take in a strip of the wall base or background above. So each moved box
// also gets its bottom side moved in by each of `bottom_shares` of its
// height and its top side by each of `top_shares`, scored and listed as the
// side moves are, and the forests' scores rank them against their parent
// (the AGR forest sees whether a box's edge points stand above the floor or
// lie below it, in the reflection). On the five validation renders (issue
// 14 note, session 19) the bottom moved in by a quarter and a half and the
// top by a quarter raised the obstacles with a box of IoU >= 0.7 in the
// first 1000 rows from 690 to 698 of 848 (the small ones on the 640x360
// render from 29.6% to 40.7%). Moving the left and right sides in too, and
// every side out, found one more but lost small ones on two renders; 100
// boxes instead of 50 one more, at twice the cost; listing the share moves
// at their full score instead of rank_weight times it one fewer.
//
// Edge trims. EdgeBoxes' boxes are tightened to the extent of the edge
// groups they hold (box_proposals.h), whatever those groups' strength, so
// a thin obstacle's box keeps a margin of floor texture, grout or a
// reflection's rim above and below it (a cable's best box 1.3-2 times its
// height on the validation renders). So the best `trim_count` boxes are
// also cut to their edges (EdgeTrim): with m(y) the working edge strength
// summed along row y of the box, its top and bottom sides move in past the
// rows of m(y) < trim_threshold * max_y m(y), its left and right sides
// likewise by the columns' sums. The trim is scored and listed as a move.
// On the five validation renders (issue 14 note, session 20) trims of the
// 200 best boxes at a quarter raised the obstacles with a box of IoU >= 0.7
// in the first 1000 rows from 698 to 704 of 848 (seven found, among them
// cables of 187 x 7 and 112 x 18 px at 1080p; one pushed past row 1000).
// With a second trim of the top and bottom sides alone, thresholds of 0.08
// / 0.15 / 0.35 / 0.5 found 698 / 701 / 702 / 700 (on 300 / 300 / 100 /
// 100 boxes), and 300 boxes lost small ones on the 1280x720 render; without
// it 100 boxes found 703, 300 the same 704.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/box_description.h"

namespace org::detect {

struct RelocalisationOptions {
  int count = 50;            // best boxes (by score) moved; 0 = off
  int step_px = 1;           // working pixels a side moves
  float rank_weight = 0.3f;  // a move's weight in the proposals' detector order
  // Share moves: the bottom side in by these shares of the box height, the
  // top side likewise (each in (0, 1); empty = none).
  std::vector<float> bottom_shares = {0.25f, 0.5f};
  std::vector<float> top_shares = {0.25f};
  // Edge trims (EdgeTrim): of the best `trim_count` boxes (0 = none), cut at
  // this share of the largest row's (column's) edge mass, in (0, 1).
  int trim_count = 200;
  float trim_threshold = 0.25f;
  bool Check(std::string* why) const;
};

// The eight side moves of `box` (working pixels): left, top, right and
// bottom side each out and in by `step` px, clipped to an image of
// `image_size`; moves that leave the box under 2 px wide or high, or that
// clipping leaves equal to `box`, are dropped.
std::vector<cv::Rect> SideMoves(const cv::Rect& box, cv::Size image_size, int step);

// The share moves of `box` (working pixels): its bottom side moved in by
// each of `bottom_shares` of its height (rounded to a pixel), then its top
// side by each of `top_shares`; moves that leave the box under 2 px high or
// equal to `box` are dropped.
std::vector<cv::Rect> ShareMoves(const cv::Rect& box, const std::vector<float>& bottom_shares,
                                 const std::vector<float>& top_shares);

// The edge trim of `box` (working pixels), read from `edge_integral`, the
// integral image (CV_64F, one row and column more than the image) of the
// working edge strength: each side moved in past the rows (columns) whose
// edge mass along the box is under `threshold` times the box's largest row
// (column) mass. None when that leaves `box` as it is or under 2 px wide or
// high, or when `box` lies outside the image.
std::optional<cv::Rect> EdgeTrim(const cv::Rect& box, const cv::Mat& edge_integral, float threshold);

// The boxes to score: the side moves and share moves of the first
// `options.count` boxes of `scored` (in decreasing score) that are proposals
// (not the caller's extra boxes, not moves themselves), then the edge trims
// of the first `options.trim_count` (with `edge_integral`, the working edge
// strength's integral image; none without it), each once, and none whose
// working box is in `scored` already. `parent[i]` is the index in
// `scored` of the box the i-th move came from (its first, when several give
// it).
std::vector<cv::Rect> RelocalisationCandidates(const std::vector<ScoredBox>& scored, cv::Size image_size,
                                               const RelocalisationOptions& options, std::vector<size_t>* parent,
                                               const cv::Mat* edge_integral = nullptr);

}  // namespace org::detect
