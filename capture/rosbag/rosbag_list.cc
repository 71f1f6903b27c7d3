#include "capture/rosbag/rosbag_list.h"

#include <algorithm>
#include <cstdio>

#include "capture/rosbag/io/bag_file.h"
#include "core/fixed_format.h"

namespace org {
namespace {

std::string Pad(const std::string& s, size_t width) { return s.size() >= width ? s : s + std::string(width - s.size(), ' '); }
std::string PadLeft(const std::string& s, size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

std::string Megabytes(uint64_t bytes) { return FormatFixed(static_cast<double>(bytes) / 1e6, 1) + " MB"; }

// Marks the topics the importer reads by type.
std::string Role(const std::string& type) {
  if (type == rosbag_io::kImageType || type == rosbag_io::kCompressedImageType) return "image";
  if (type == rosbag_io::kOdometryType) return "odometry";
  if (type == rosbag_io::kTransformType || type == rosbag_io::kLegacyTransformType) return "odometry (--tf)";
  return "";
}

std::string ListOne(const rosbag_io::BagSummary& s) {
  const double span = s.end_time - s.start_time;
  std::string text = "bag " + s.path.string() + "  " + Megabytes(s.size_bytes) + "\n";
  text += "  time " + FormatFixed(s.start_time, 3) + " .. " + FormatFixed(s.end_time, 3) + " (" + FormatFixed(span, 3) +
          " s), " + std::to_string(s.messages) + " messages, " + std::to_string(s.topics.size()) + " topics\n";
  size_t name_width = 5, type_width = 4;
  for (const rosbag_io::TopicInfo& t : s.topics) {
    name_width = std::max(name_width, t.name.size());
    type_width = std::max(type_width, t.type.size());
  }
  text += "  " + Pad("topic", name_width) + "  " + Pad("type", type_width) +
          "  messages   rate Hz   first s    last s  read as\n";
  for (const rosbag_io::TopicInfo& t : s.topics) {
    text += "  " + Pad(t.name, name_width) + "  " + Pad(t.type, type_width) + "  " +
            PadLeft(std::to_string(t.messages), 8) + "  " + PadLeft(FormatFixed(t.RateHz(), 2), 8) + "  " +
            PadLeft(FormatFixed(t.first_time - s.start_time, 3), 8) + "  " +
            PadLeft(FormatFixed(t.last_time - s.start_time, 3), 8) + "  " + Role(t.type) + "\n";
  }
  return text;
}

}  // namespace

std::string RunRosbagListImpl(const std::vector<std::filesystem::path>& bags) {
  std::string text;
  for (const std::filesystem::path& path : bags) {
    const rosbag_io::BagFile bag(path);
    if (!text.empty()) text += "\n";
    text += ListOne(bag.summary());
  }
  return text;
}

}  // namespace org
