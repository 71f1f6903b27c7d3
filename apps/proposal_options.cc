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

void AddFarFloorOptions(CLI::App* cmd, detect::FarFloorOverrides* o) {
  const detect::FarFloorOptions d;
  auto num = [](double v) { return CLI::detail::to_string(v); };
  cmd->add_option("--far-floor", o->mode,
                  "Far-floor proposals: 'on' (the band of the image where the floor lies " + num(d.near_distance) +
                      " to " + num(d.far_distance) +
                      " m ahead\nis cut from the full-size input at " + num(d.scale) + " times the working scale and EdgeBoxes searches "
                      "it for small\nboxes, which are scored with the others and keep their finer sides: a far "
                      "wallet is 10 x 6\nworking px; needs a ground plane; an input no wider than the working width "
                      "has no finer scale,\nand its band is searched at the working scale, for small boxes only) "
                      "or 'off'.\nEmpty = on (detect/far_floor_proposals.h)")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--far-floor-edges", o->edges,
                  "The band's edges: 'guided' (its grey-level gradient maxima where the learned working edges\n"
                  "are, with their strengths: 3 ms) or 'detector' (the detector's own edges run on the band:\n"
                  "about as good, 50 ms more at 1080p). Empty = guided")
      ->check(CLI::IsMember({"guided", "detector"}));
  cmd->add_option("--far-floor-scale", o->scale,
                  "The band's resolution over the working image's, in (1, 4]; at most the input's own\n(< 0 = the "
                  "default, " + num(d.scale) + ")");
  cmd->add_option("--far-floor-near", o->near_distance,
                  "The band's nearest floor, m ahead (< 0 = the default, " + num(d.near_distance) + ")");
  cmd->add_option("--far-floor-far", o->far_distance,
                  "The band's farthest floor, m ahead, with obstacles up to " + num(d.max_height) +
                      " m tall standing there\n(< 0 = the default, " + num(d.far_distance) + ")");
  cmd->add_option("--far-floor-boxes", o->max_boxes,
                  "Boxes the band's search keeps (< 0 = the default, " + std::to_string(d.max_boxes) + ")");
}

}  // namespace org::apps
