#pragma once

// The probability map's flags that `org detect`, `org eval` and `org bench`
// share (detect/probability_map.h): how the map is normalised (and its
// floor), the crowd limit on the boxes it keeps, whether the plane sweep
// keeps reflections out, the area opening and the refinement.
// They bind to a detect::MapOverrides, whose empty / negative fields keep the
// detector's defaults.

#include <CLI/CLI.hpp>

#include "detect/probability_map.h"

namespace org::apps {

void AddMapOptions(CLI::App* cmd, detect::MapOverrides* map);

}  // namespace org::apps
