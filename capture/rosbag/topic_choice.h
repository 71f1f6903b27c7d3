#pragma once

// Which topics of a bag `org import rosbag` reads: the one named on the
// command line, checked to exist with an accepted type, or else the only
// topic of an accepted type. Several candidates (or none) stop the import
// with a UsageError that lists them, so the user can name one.

#include <string>
#include <vector>

#include "capture/rosbag/io/bag_file.h"

namespace org {

// `what` names the kind in messages ("image", "odometry"), `flag` the option
// that names it ("--image-topic").
std::string ChooseTopic(const rosbag_io::BagSummary& bag, const std::string& given,
                        const std::vector<std::string>& types, const std::string& what, const std::string& flag);

}  // namespace org
