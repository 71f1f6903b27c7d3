#include "detect/proposal_ranking.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "core/error.h"

namespace org::detect {

std::string ProposalOrderName(ProposalOrder order) {
  switch (order) {
    case ProposalOrder::kDetectorScore: return "detector";
    case ProposalOrder::kEdgeBoxes: return "edgeboxes";
    case ProposalOrder::kFused: return "fused";
  }
  return "unknown";
}

ProposalOrder ParseProposalOrder(const std::string& name) {
  for (ProposalOrder o : {ProposalOrder::kDetectorScore, ProposalOrder::kEdgeBoxes, ProposalOrder::kFused}) {
    if (name == ProposalOrderName(o)) return o;
  }
  throw Error("proposal order: expected 'detector', 'edgeboxes' or 'fused', got '" + name + "'");
}

bool ProposalRankingOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (!(relocalised_weight >= 0.f && relocalised_weight <= 1.f)) {
    out << "relocalised_weight must be in [0, 1], got " << relocalised_weight << "; ";
  }
  if (!(fusion_k > 0.f && std::isfinite(fusion_k))) out << "fusion_k must be > 0, got " << fusion_k << "; ";
  if (!(fusion_edgeboxes_weight >= 0.f && std::isfinite(fusion_edgeboxes_weight))) {
    out << "fusion_edgeboxes_weight must be >= 0, got " << fusion_edgeboxes_weight << "; ";
  }
  if (why) *why = out.str();
  return out.str().empty();
}

namespace {

// The proposals of `boxes` (in the detector's order, as FrameResult keeps
// them) sorted by `value`, decreasing, ties in the input order.
std::vector<RankedProposal> SortedBy(std::vector<RankedProposal> ranked) {
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const RankedProposal& a, const RankedProposal& b) { return a.value > b.value; });
  return ranked;
}

std::vector<RankedProposal> DetectorOrder(const std::vector<const ScoredBox*>& pool, float relocalised_weight) {
  std::vector<RankedProposal> ranked;
  for (const ScoredBox* b : pool) ranked.push_back({b, b->relocalised ? relocalised_weight * b->score : b->score});
  return SortedBy(std::move(ranked));
}

std::vector<RankedProposal> EdgeBoxesOrder(const std::vector<const ScoredBox*>& pool) {
  std::vector<RankedProposal> ranked;
  for (const ScoredBox* b : pool) {
    if (!b->relocalised) ranked.push_back({b, b->objectness});
  }
  return SortedBy(std::move(ranked));
}

std::vector<RankedProposal> FusedOrder(const std::vector<const ScoredBox*>& pool, const ProposalRankingOptions& o) {
  const std::vector<RankedProposal> detector = DetectorOrder(pool, o.relocalised_weight);
  const std::vector<RankedProposal> edgeboxes = EdgeBoxesOrder(pool);
  std::unordered_map<const ScoredBox*, size_t> edge_rank;
  for (size_t r = 0; r < edgeboxes.size(); ++r) edge_rank.emplace(edgeboxes[r].box, r);
  const double k = o.fusion_k, w = o.fusion_edgeboxes_weight, scale = k / (1.0 + w);
  std::vector<RankedProposal> fused;
  for (size_t r = 0; r < detector.size(); ++r) {
    double v = 1.0 / (k + static_cast<double>(r));
    const auto e = edge_rank.find(detector[r].box);
    if (e != edge_rank.end()) v += w / (k + static_cast<double>(e->second));
    fused.push_back({detector[r].box, static_cast<float>(scale * v)});
  }
  return SortedBy(std::move(fused));  // ties: the detector's order
}

}  // namespace

std::vector<RankedProposal> RankProposals(const std::vector<ScoredBox>& boxes, const ProposalRankingOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("proposal ranking: " + why);
  std::vector<const ScoredBox*> pool;
  for (const ScoredBox& b : boxes) {
    if (b.extra_index < 0) pool.push_back(&b);
  }
  switch (options.order) {
    case ProposalOrder::kDetectorScore: return DetectorOrder(pool, options.relocalised_weight);
    case ProposalOrder::kEdgeBoxes: return EdgeBoxesOrder(pool);
    case ProposalOrder::kFused: return FusedOrder(pool, options);
  }
  return {};
}

}  // namespace org::detect
