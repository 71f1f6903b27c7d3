#include "apps/proposal_options.h"

namespace org::apps {

CLI::Option* AddProposalNmsOption(CLI::App* cmd, float* beta) {
  return cmd
      ->add_option("--proposal-nms", *beta,
                   "IoU above which EdgeBoxes' NMS drops a proposal for a better one (<= 0 = detection's\n"
                   "0.9: the forests re-rank the pool, and the near copies are what IoU 0.7 needs; the\n"
                   "forests were trained on 0.75, which gives slightly fewer false blobs; detect/detector.h\n"
                   "DetectionProposalOptions)")
      ->capture_default_str();
}

}  // namespace org::apps
