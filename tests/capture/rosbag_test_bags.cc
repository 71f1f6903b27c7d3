#include "tests/capture/rosbag_test_bags.h"

#include <cmath>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

namespace org::testing {
namespace {

geometry_msgs::Quaternion YawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.w = std::cos(yaw / 2);
  q.z = std::sin(yaw / 2);
  return q;
}

}  // namespace

struct TestBagWriter::Impl {
  rosbag::Bag bag;
  bool open = false;
};

TestBagWriter::TestBagWriter(const std::filesystem::path& path, const std::string& compression, uint32_t chunk_threshold)
    : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(path.string(), rosbag::bagmode::Write);
  impl_->open = true;
  impl_->bag.setCompression(compression == "bz2"   ? rosbag::compression::BZ2
                            : compression == "lz4" ? rosbag::compression::LZ4
                                                   : rosbag::compression::Uncompressed);
  impl_->bag.setChunkThreshold(chunk_threshold);
}

TestBagWriter::~TestBagWriter() { Close(); }

void TestBagWriter::Close() {
  if (!impl_->open) return;
  impl_->bag.close();
  impl_->open = false;
}

void TestBagWriter::WriteImage(const std::string& topic, double stamp, double bag_time, const std::string& encoding,
                               int width, int height, int step, const std::vector<uint8_t>& data,
                               const std::string& frame_id) {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(stamp);
  m.header.frame_id = frame_id;
  m.encoding = encoding;
  m.width = width;
  m.height = height;
  m.step = step;
  m.data = data;
  impl_->bag.write(topic, ros::Time(bag_time), m);
}

void TestBagWriter::WriteCompressedImage(const std::string& topic, double stamp, double bag_time,
                                         const std::string& format, const std::vector<uint8_t>& data) {
  sensor_msgs::CompressedImage m;
  m.header.stamp = ros::Time(stamp);
  m.header.frame_id = "camera";
  m.format = format;
  m.data = data;
  impl_->bag.write(topic, ros::Time(bag_time), m);
}

void TestBagWriter::WriteOdometry(const std::string& topic, double stamp, double bag_time, const BagPose2& pose,
                                  double v, double w, const std::string& frame, const std::string& child) {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time(stamp);
  m.header.frame_id = frame;
  m.child_frame_id = child;
  m.pose.pose.position.x = pose.x;
  m.pose.pose.position.y = pose.y;
  m.pose.pose.orientation = YawQuaternion(pose.yaw);
  m.twist.twist.linear.x = v;
  m.twist.twist.angular.z = w;
  impl_->bag.write(topic, ros::Time(bag_time), m);
}

void TestBagWriter::WriteTransforms(const std::string& topic, double stamp, double bag_time,
                                    const std::vector<Transform>& transforms) {
  tf2_msgs::TFMessage m;
  for (const Transform& t : transforms) {
    geometry_msgs::TransformStamped s;
    s.header.stamp = ros::Time(stamp);
    s.header.frame_id = t.parent;
    s.child_frame_id = t.child;
    s.transform.translation.x = t.pose.x;
    s.transform.translation.y = t.pose.y;
    s.transform.translation.z = t.z;
    s.transform.rotation = YawQuaternion(t.pose.yaw);
    m.transforms.push_back(s);
  }
  impl_->bag.write(topic, ros::Time(bag_time), m);
}

}  // namespace org::testing
