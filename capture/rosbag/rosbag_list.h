#pragma once

// `org import rosbag --list`: what is in ROS 1 bags, from their index
// (no message data is read): per bag its size, time span and message count;
// per topic its type, messages, mean rate and time span (s from the bag's
// start), with the topics `org import rosbag` would pick marked.

#include <filesystem>
#include <string>
#include <vector>

namespace org {

// Throws org::Error naming the bag when one is not readable.
std::string RunRosbagListImpl(const std::vector<std::filesystem::path>& bags);

}  // namespace org
