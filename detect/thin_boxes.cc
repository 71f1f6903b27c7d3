#include "detect/thin_boxes.h"

#include <sstream>

#include "detect/box_area_index.h"

namespace org::detect {

bool ThinBoxOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (count < 0) out << "thin_boxes.count must be >= 0, got " << count << "; ";
  if (!(min_aspect_ratio >= 1.f)) out << "thin_boxes.min_aspect_ratio must be >= 1, got " << min_aspect_ratio << "; ";
  if (!(max_aspect_ratio >= min_aspect_ratio)) {
    out << "thin_boxes.max_aspect_ratio must be >= min_aspect_ratio (" << min_aspect_ratio << "), got "
        << max_aspect_ratio << "; ";
  }
  if (!(alpha > 0.f && alpha < 1.f)) out << "thin_boxes.alpha must be in (0, 1), got " << alpha << "; ";
  if (why) *why = out.str();
  return out.str().empty();
}

ProposalOptions ThinBoxSearchOptions(const ProposalOptions& base, const ThinBoxOptions& options) {
  ProposalOptions o = base;
  o.min_aspect_ratio = options.min_aspect_ratio;
  o.max_aspect_ratio = options.max_aspect_ratio;
  o.wide_only = true;
  o.alpha = options.alpha;
  o.max_boxes = options.count;
  o.large_boxes = 0;
  o.mirror_splits = 0;
  return o;
}

std::vector<BoxProposal> ProposeThinBoxes(const EdgeBoxScorer& scorer, const ProposalOptions& base,
                                          const ThinBoxOptions& options, const std::vector<cv::Rect2f>& listed) {
  if (options.count == 0) return {};
  BoxAreaIndex index;
  for (const cv::Rect2f& b : listed) index.Add(b);
  std::vector<BoxProposal> thin;
  for (const BoxProposal& p : scorer.Search(ThinBoxSearchOptions(base, options))) {
    if (!index.Covers(p.box, base.beta)) thin.push_back(p);
  }
  return thin;
}

}  // namespace org::detect
