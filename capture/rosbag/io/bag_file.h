#pragma once

// A ROS 1 bag opened for reading, through ROS's own bag library
// (rosbag_storage, Debian's librosbag-storage-dev) and message definitions;
// the importer (capture/rosbag/rosbag_import.h) never sees a ROS type.
//
// This folder (capture/rosbag/io/) is the only code that includes ROS
// headers. It is compiled as C++17: ROS 1's generated message headers use
// std::allocator<void>::rebind, which C++20 removed. Its headers therefore
// use only the standard library, OpenCV and core/error.h.
//
// Messages come in bag (receipt) time order, decoded: nav_msgs/Odometry and
// tf2_msgs/TFMessage as plain poses, sensor_msgs/Image (bgr8, rgb8, mono8,
// bgra8, rgba8, bayer_*8, converted by cv_bridge) and
// sensor_msgs/CompressedImage (jpeg, png) as 8-bit BGR images. Times are
// seconds (sec + 1e-9 nsec as a double: 0.24 us resolution at Unix times).
//
// Faults: a message whose data cannot be read (a compressed chunk that fails
// its integrity check, a record cut short, a length past the chunk, image
// data shorter than step x height, an image that does not decode) goes to
// the caller's fault handler with where it sits; the handler throws to stop
// or returns to skip the message. An uncompressed chunk has no checksum: bytes
// flipped inside its message data are not detectable by any reader.
// An encoding no converter handles is not a fault but an error (org::Error).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org::rosbag_io {

// The ROS type names the importer reads.
inline constexpr const char* kImageType = "sensor_msgs/Image";
inline constexpr const char* kCompressedImageType = "sensor_msgs/CompressedImage";
inline constexpr const char* kOdometryType = "nav_msgs/Odometry";
inline constexpr const char* kTransformType = "tf2_msgs/TFMessage";
// tf's own name for the same message (same definition and md5), in bags
// recorded before ROS Hydro.
inline constexpr const char* kLegacyTransformType = "tf/tfMessage";

struct TopicInfo {
  std::string name;
  std::string type;        // e.g. "sensor_msgs/Image"
  uint64_t messages = 0;
  double first_time = 0.0; // bag time of the first and last message (s)
  double last_time = 0.0;
  // Mean rate (Hz) between the first and last message; 0 for < 2 messages.
  double RateHz() const;
};

struct BagSummary {
  std::filesystem::path path;
  uint64_t size_bytes = 0;
  double start_time = 0.0;  // bag time span (s)
  double end_time = 0.0;
  uint64_t messages = 0;
  std::vector<TopicInfo> topics;  // sorted by name
  const TopicInfo* Find(const std::string& topic) const;
};

struct Pose {
  double x = 0, y = 0, z = 0;             // m
  double qx = 0, qy = 0, qz = 0, qw = 1;  // Hamilton, as written in the message
};

// nav_msgs/Odometry: the pose of child_frame_id in frame_id, the twist in
// child_frame_id.
struct OdometryMessage {
  double stamp = 0.0;  // header.stamp (s)
  std::string frame_id, child_frame_id;
  Pose pose;
  double vx = 0, vy = 0, vz = 0, wx = 0, wy = 0, wz = 0;
};

// One transform of a tf2_msgs/TFMessage: the pose of `child` in `parent`.
struct TransformMessage {
  double stamp = 0.0;
  std::string parent, child;  // leading '/' removed
  Pose pose;
};

struct ImageMessage {
  double stamp = 0.0;     // header.stamp (s)
  std::string frame_id;
  std::string encoding;   // Image.encoding, or CompressedImage.format
  bool compressed = false;
  cv::Mat bgr;            // 8-bit, 3 channels
};

// Where a message sits: its topic, bag time and index among the messages
// of the visited topics (0-based, bag time order).
struct MessagePlace {
  std::string topic;
  double bag_time = 0.0;
  uint64_t index = 0;
};

struct ReadFault {
  MessagePlace place;
  std::string what;  // rosbag's or the decoder's message
};
// Throws to stop reading, returns to skip the message.
using FaultHandler = std::function<void(const ReadFault&)>;

// The bag time window to visit (s); the default is the whole bag.
struct TimeWindow {
  double begin = 0.0;
  double end = std::numeric_limits<double>::infinity();
};

// The image encodings read (sensor_msgs/image_encodings names).
const std::vector<std::string>& SupportedImageEncodings();

class BagFile {
 public:
  // Opens and reads the bag's index. Throws org::Error naming the file when
  // it is missing, not a ROS 1 (v2.0) bag, or its index is unreadable (a bag
  // cut short while recording has none: `rosbag reindex` rebuilds it).
  explicit BagFile(const std::filesystem::path& path);
  ~BagFile();
  BagFile(const BagFile&) = delete;
  BagFile& operator=(const BagFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Topics, types, counts and times, from the index (reads no message data).
  const BagSummary& summary() const { return summary_; }
  // Messages of `topic` in `window` (from the index).
  uint64_t Count(const std::string& topic, const TimeWindow& window) const;

  // Visit the messages of one topic in `window`, decoded. A message of
  // another type on the topic is an error. `on_fault` receives the messages
  // whose data cannot be read.
  void ForEachOdometry(const std::string& topic, const TimeWindow& window,
                       const std::function<void(const OdometryMessage&, const MessagePlace&)>& visit,
                       const FaultHandler& on_fault) const;
  // Every transform of every tf2_msgs/TFMessage on `topic`.
  void ForEachTransform(const std::string& topic, const TimeWindow& window,
                        const std::function<void(const TransformMessage&, const MessagePlace&)>& visit,
                        const FaultHandler& on_fault) const;
  // sensor_msgs/Image or sensor_msgs/CompressedImage, by the topic's type.
  // An encoding outside SupportedImageEncodings() (raw) or a compressed
  // format other than jpeg/png at 8 bits throws org::Error naming the bag,
  // topic, message and encoding.
  void ForEachImage(const std::string& topic, const TimeWindow& window,
                    const std::function<void(const ImageMessage&, const MessagePlace&)>& visit,
                    const FaultHandler& on_fault) const;

 private:
  struct Impl;
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
  BagSummary summary_;
};

}  // namespace org::rosbag_io
