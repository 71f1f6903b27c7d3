#pragma once

// Relocalisation: side moves of the best-scored boxes, scored after the pool.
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

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/box_description.h"

namespace org::detect {

struct RelocalisationOptions {
  int count = 50;            // best boxes (by score) moved; 0 = off
  int step_px = 1;           // working pixels a side moves
  float rank_weight = 0.3f;  // a move's weight in the proposals' detector order
  bool Check(std::string* why) const;
};

// The eight side moves of `box` (working pixels): left, top, right and
// bottom side each out and in by `step` px, clipped to an image of
// `image_size`; moves that leave the box under 2 px wide or high, or that
// clipping leaves equal to `box`, are dropped.
std::vector<cv::Rect> SideMoves(const cv::Rect& box, cv::Size image_size, int step);

// The boxes to score: the side moves of the first `options.count` boxes of
// `scored` (in decreasing score) that are proposals (not the caller's extra
// boxes, not moves themselves), each once, and none whose working box is in
// `scored` already. `parent[i]` is the index in `scored` of the box the i-th
// move came from (its first, when several give it).
std::vector<cv::Rect> RelocalisationCandidates(const std::vector<ScoredBox>& scored, cv::Size image_size,
                                               const RelocalisationOptions& options, std::vector<size_t>* parent);

}  // namespace org::detect
