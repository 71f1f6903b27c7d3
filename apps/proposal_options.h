#pragma once

// The proposal flags that `org detect`, `org eval` and `org bench` share
// (detect/box_proposals.h, DetectionProposalOptions in detect/detector.h).

#include <CLI/CLI.hpp>

namespace org::apps {

// --proposal-nms: EdgeBoxes' NMS IoU (ProposalOptions::beta) into *beta;
// <= 0 keeps detection's default.
CLI::Option* AddProposalNmsOption(CLI::App* cmd, float* beta);

}  // namespace org::apps
