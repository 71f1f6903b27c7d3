#pragma once

// The proposal flags that `org detect`, `org eval` and `org bench` share
// (detect/box_proposals.h, DetectionProposalOptions in detect/detector.h).

#include <CLI/CLI.hpp>

#include "detect/far_floor_proposals.h"

namespace org::apps {

// --proposal-nms: EdgeBoxes' NMS IoU (ProposalOptions::beta) into *beta;
// <= 0 keeps detection's default.
CLI::Option* AddProposalNmsOption(CLI::App* cmd, float* beta);

// --far-floor, --far-floor-edges, --far-floor-scale, --far-floor-near,
// --far-floor-far, --far-floor-boxes: the finer far-floor proposals
// (detect/far_floor_proposals.h) into *overrides.
void AddFarFloorOptions(CLI::App* cmd, detect::FarFloorOverrides* overrides);

}  // namespace org::apps
