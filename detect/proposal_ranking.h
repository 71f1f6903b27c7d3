#pragma once

// The ranking of a frame's proposals in <frame>_proposals.csv, the list an
// outside consumer reads as "the top N proposals" (ProposalsCsv,
// detect/detect_runner.h). Three orders of the same scored pool
// (FrameResult::boxes, less a caller's extra boxes), each with its value
// column, decreasing, ties kept in the detector's order:
//
//  - kDetectorScore: the detector's score of each box, its forest's
//    predicted IoU with an obstacle (the score the map is painted with).
//    The forests re-rank the EdgeBoxes pool the way a second-stage proposal
//    scorer does. A relocalised box (detect/box_relocalisation.h), a near
//    copy of a box listed before it, comes in at relocalised_weight times
//    its score, after the distinct boxes of similar score.
//  - kEdgeBoxes: EdgeBoxes' objectness, the edge stage's own ranking; the
//    relocalised boxes, which it never proposed, are left out.
//  - kFused: reciprocal rank fusion (Cormack, Clarke and Buettcher, SIGIR
//    2009) of the two,
//        v = 1 / (k + r_d) + w / (k + r_e),
//    r_d, r_e the box's 0-based ranks in the two orders (no second term for
//    a relocalised box), scaled by k / (1 + w) so that a box first in both
//    has 1. The two orders fail on different obstacles: the forests know
//    what obstacles look like (stools, wallets), but on a look they were not
//    trained on they rank thin ones badly (cables on a plain-look 1280x720
//    render: a box of IoU >= 0.7 in the top 1000 for 21% by the detector,
//    42% by EdgeBoxes). A large k keeps the fusion close to the detector's
//    order for its first hundreds of boxes and brings in EdgeBoxes' best;
//    the price is the detector's boxes of ranks 800-1000, pushed past 1000.
//    k 400, w 0.2 (issue 14 note, session 17; detection's NMS then at 0.85):
//    top 1000 at IoU 0.7 on five validation renders 80.6 / 85.8 / 72.7 /
//    77.0 / 70.2 by the detector, 80.6 / 86.3 / 74.4 / 77.0 / 70.2 fused;
//    w 0.3 gave 80.6 / 86.3 / 77.7 / 76.6 / 68.1.

#include <string>
#include <vector>

#include "detect/box_description.h"

namespace org::detect {

enum class ProposalOrder { kDetectorScore, kEdgeBoxes, kFused };

// "detector", "edgeboxes" or "fused" (the --proposals-order values).
std::string ProposalOrderName(ProposalOrder order);
// Throws org::Error naming the value and the accepted ones.
ProposalOrder ParseProposalOrder(const std::string& name);

struct ProposalRankingOptions {
  ProposalOrder order = ProposalOrder::kFused;
  float relocalised_weight = 0.3f;   // RelocalisationOptions::rank_weight
  float fusion_k = 400.f;            // kFused: k
  float fusion_edgeboxes_weight = 0.2f;  // kFused: w
  bool Check(std::string* why) const;
};

struct RankedProposal {
  const ScoredBox* box = nullptr;
  float value = 0.f;  // the order's value (the CSV's objectness column)
};

// The proposals of `boxes` (those with extra_index < 0) in the order of
// `options`, best first. Throws org::UsageError when the options fail Check().
std::vector<RankedProposal> RankProposals(const std::vector<ScoredBox>& boxes,
                                          const ProposalRankingOptions& options = {});

}  // namespace org::detect
