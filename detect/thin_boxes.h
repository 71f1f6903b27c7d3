#pragma once

// Stage 5b: thin boxes, for obstacles far wider than tall (a cable on the
// floor, a floor-level bar), listed among the proposals after the map.
//
// EdgeBoxes' search (box_proposals.h) looks at windows up to an aspect ratio
// of about 4 and keeps boxes up to max_aspect_ratio (6): a 99 x 14 px cable
// at 1920x1080 (aspect 7) can at best get a box of IoU 0.85 with it, a
// 93 x 9 one (aspect 10) 0.58, so at box IoU 0.7 it is missed whatever the
// ranking. Letting the frame's search look wider (max_aspect_ratio 10)
// found 8 more of the 35 obstacles of aspect > 6 on the five validation
// renders but lost 12 others: the wide windows crowd the pool, its mirror
// splits and the best boxes the relocalisation moves.
//
// So a second search, on the same edge groups, looks only at wide windows
// (aspect from min_aspect_ratio, less half a step of the window grid, up to
// max_aspect_ratio) on a coarser grid (alpha), and keeps `count` boxes.
// Those not already listed (box IoU >= the pool's NMS beta with a proposal
// or a relocalised box) are described and scored by the forests like any
// box, after the pool: they are listed among the proposals at their own
// score, but they are not painted into the map (the forests were trained on
// the pool without them), nor moved by the relocalisation.
//
// On the five validation renders (issue 14 note, session 22), top 1000 at
// box IoU 0.7: 713 -> 719 of 848 obstacles (of aspect > 6: 11 -> 18 of 35,
// cables of 102 x 13 to 249 x 31 px at 1080p), one pushed past row 1000;
// about 4 ms per frame. Windows of both orientations on the frame's grid
// (alpha 0.65) found 2 more at 10 ms.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/box_proposals.h"

namespace org::detect {

struct ThinBoxOptions {
  int count = 200;                // boxes the search keeps (0 = off)
  float min_aspect_ratio = 6.f;   // width over height, from the frame search's max_aspect_ratio...
  float max_aspect_ratio = 12.f;  // ...up to this
  float alpha = 0.55f;            // the search's window grid (ProposalOptions::alpha)
  bool Check(std::string* why) const;
};

// The thin-box search's options: `base`'s (the frame's search), with the
// aspect ratios, wide windows only, the grid and the box count above, and
// no large boxes or mirror splits.
ProposalOptions ThinBoxSearchOptions(const ProposalOptions& base, const ThinBoxOptions& options);

// The thin-box search on `scorer`'s edges (working pixels, best first),
// without the boxes that `listed` covers at box IoU >= base.beta; none
// with options.count 0.
std::vector<BoxProposal> ProposeThinBoxes(const EdgeBoxScorer& scorer, const ProposalOptions& base,
                                          const ThinBoxOptions& options, const std::vector<cv::Rect2f>& listed);

}  // namespace org::detect
