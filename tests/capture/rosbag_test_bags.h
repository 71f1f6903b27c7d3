#pragma once

// Writes small ROS 1 bags for the tests of `org import rosbag`, through the
// rosbag API itself (rosbag::Bag::write with the real message types), so the
// importer is checked against the format as ROS writes it. Compiled as C++17
// (ROS 1's message headers do not build as C++20); this header is ROS-free.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace org::testing {

struct BagPose2 {
  double x = 0, y = 0, yaw = 0;
};

class TestBagWriter {
 public:
  // compression: "none", "bz2" or "lz4"; chunk_threshold in bytes (rosbag's default 768 KiB).
  explicit TestBagWriter(const std::filesystem::path& path, const std::string& compression = "none",
                         uint32_t chunk_threshold = 768 * 1024);
  ~TestBagWriter();
  TestBagWriter(const TestBagWriter&) = delete;
  TestBagWriter& operator=(const TestBagWriter&) = delete;

  // sensor_msgs/Image with `data` of step x height bytes.
  void WriteImage(const std::string& topic, double stamp, double bag_time, const std::string& encoding, int width,
                  int height, int step, const std::vector<uint8_t>& data, const std::string& frame_id = "camera");
  // sensor_msgs/CompressedImage.
  void WriteCompressedImage(const std::string& topic, double stamp, double bag_time, const std::string& format,
                            const std::vector<uint8_t>& data);
  // nav_msgs/Odometry: a planar pose (and twist v, w in the base frame).
  void WriteOdometry(const std::string& topic, double stamp, double bag_time, const BagPose2& pose, double v = 0,
                     double w = 0, const std::string& frame = "odom", const std::string& child = "base_footprint");
  // tf2_msgs/TFMessage holding one transform per (parent, child, pose).
  struct Transform {
    std::string parent, child;
    BagPose2 pose;
    double z = 0;
  };
  void WriteTransforms(const std::string& topic, double stamp, double bag_time, const std::vector<Transform>& transforms);
  // Finishes the index; idempotent (the destructor calls it).
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace org::testing
