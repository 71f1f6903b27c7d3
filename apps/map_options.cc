#include "apps/map_options.h"

namespace org::apps {

void AddMapOptions(CLI::App* cmd, detect::MapOverrides* map) {
  cmd->add_option("--map", map->normalisation,
                  "Normalisation of the probability map: 'floored-maximum' (the weight-decayed boxes divided by\n"
                  "the frame's maximum where it is above --map-floor, else by the floor: a frame whose boxes all\n"
                  "score low is not blown up to 1), 'paper' (divided by the frame's maximum, so a frame without\n"
                  "obstacles still peaks at 1), 'unnormalised' (the sum, clamped at 1) or 'weighted-mean' (the\n"
                  "sum over the sum of its weights 1/k: one box gives its score). Empty = the detector's\n"
                  "default, floored-maximum")
      ->check(CLI::IsMember({"", "floored-maximum", "paper", "unnormalised", "weighted-mean"}));
  cmd->add_option("--map-floor", map->normalisation_floor,
                  "The floor c of --map floored-maximum: the map is divided by max(its maximum, c) (< 0 = the\n"
                  "default, 1.5)")
      ->capture_default_str();
  cmd->add_option("--map-crowd", map->crowd_limit,
                  "Crowd limit of the map's boxes: a box overlapping at least this many boxes already kept (at\n"
                  "IoU > 0.4) is skipped and takes no place among the top 50, so strong obstacles do not fill the\n"
                  "map's budget (0 = off, the paper's; < 0 = the detector's default, 2)")
      ->capture_default_str();
  cmd->add_option("--plane-sweep", map->plane_sweep,
                  "Reflections in the map: 'on' (each box's weights times 1 - e, e the plane sweep's evidence that\n"
                  "a pixel lies below the floor: an obstacle's box no longer paints its textured mirror image;\n"
                  "paired frames, with the colour refinement; detect/plane_sweep.h) or 'off'. Empty = the\n"
                  "detector's default, on")
      ->check(CLI::IsMember({"", "on", "off"}));
  cmd->add_option("--map-min-blob", map->min_blob,
                  "Area opening of the map: blobs smaller than this share of the image are removed at every\n"
                  "threshold (detect/area_opening.h; 0 = off; < 0 = the detector's default, 3e-4)")
      ->capture_default_str();
  cmd->add_option("--map-refine", map->refine,
                  "Map refinement: 'none' (every kept box paints its whole area, the paper's), 'colour' (each box\n"
                  "paints its pixels by how much their colour belongs to the box rather than to its surround) or\n"
                  "'tight-box' (each box paints the bounding box of those pixels, the rest of it faintly); see\n"
                  "detect/map_refinement.h. Empty = the detector's default, colour")
      ->check(CLI::IsMember({"", "none", "colour", "tight-box"}));
}

}  // namespace org::apps
