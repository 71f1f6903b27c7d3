#pragma once

// Proposals for an obstacle standing on a mirror-like floor: the upper part
// of a box that holds the obstacle and its reflection as one object.
//
// On a glossy floor an obstacle and its mirror image meet at the contact
// line and form one closed outline; the contact line itself is a weak edge
// (the colours above and below it are the same object's). EdgeBoxes then
// ranks the union box high and the obstacle's own box low: the union has
// pixel IoU ~0.5 with the obstacle, and no proposal fits it (the paper's
// problem, seen by the proposal stage; issue 15 note: on an ORG-like low
// rig a third of the obstacles got no proposal, most of them with a best
// proposal of IoU 0.40-0.47 and a fill of 0.9).
//
// For a point at height h above the floor, at depth Z from a camera of
// height c, a level pinhole camera sees it f (c - h) / Z below the
// principal row, and its reflection (height -h) f (c + h) / Z: the contact
// row (h = 0) lies half-way between the obstacle's top and its mirror
// image's bottom. A tilted camera moves it by a few per cent. So for each
// of the `count` best proposals the upper half [x, y, w, h / 2] is proposed
// too, unless it breaks the size limits or a proposal (or an earlier split)
// already covers it at box IoU >= beta. (Trying shares of 0.42 ... 0.58 of
// the height and keeping the one of highest objectness found no more
// obstacles on the ORG-like validation render: the contact line is a weak
// edge at best, and any such box cuts the obstacle's sides, which go on
// into the reflection.) Its objectness is the scorer's (0 below min_score:
// a split is kept all the same, its lower side cutting the obstacle's
// outline is what lowers it). The forests then
// tell the obstacle (above the floor) from the reflection (the union's
// lower half, below it), as for any other box.

#include <vector>

#include "detect/box_proposals.h"

namespace org::detect {

// `proposals` in decreasing objectness (from scorer.Propose()); returns them
// with the upper halves of the first `count` added, in decreasing
// objectness (stable: a split comes after the proposals that score the
// same). `options` are the scorer's (size limits, beta).
std::vector<BoxProposal> AddMirrorSplits(const EdgeBoxScorer& scorer, const ProposalOptions& options,
                                         cv::Size image_size, std::vector<BoxProposal> proposals, int count);

}  // namespace org::detect
