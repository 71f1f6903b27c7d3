#include "capture/rosbag/io/bag_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>

#include <console_bridge/console.h>
#include <cv_bridge/cv_bridge.h>
#include <nav_msgs/Odometry.h>
#include <opencv2/imgproc.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_msgs/TFMessage.h>

#include "core/error.h"
#include "core/logging.h"

namespace fs = std::filesystem;

namespace org::rosbag_io {
namespace {

// rosbag reports through console_bridge, whose default handler prints to
// stdout; libraries never do. Its messages go to the debug log instead
// (every failure also surfaces as an exception).
class ConsoleToLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* file, int line) override {
    Log().debug("rosbag ({}): {}", level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN ? "warning" : "info", text);
  }
};

void RouteConsoleBridgeToLog() {
  static std::once_flag once;
  static ConsoleToLog handler;
  std::call_once(once, [] {
    console_bridge::useOutputHandler(&handler);
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  });
}

double Seconds(const ros::Time& t) { return t.toSec(); }

ros::Time RosTime(double seconds, const ros::Time& fallback) {
  if (!std::isfinite(seconds) || seconds < 0 || seconds > static_cast<double>(ros::TIME_MAX.sec)) return fallback;
  return ros::Time(seconds);
}

std::string StripSlash(const std::string& frame) { return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame; }

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string Where(const fs::path& bag, const MessagePlace& p) {
  std::ostringstream s;
  s.precision(15);
  s << bag.string() << ": topic " << p.topic << ", message " << p.index + 1 << " (bag time " << p.bag_time << " s)";
  return s.str();
}

Pose ToPose(const geometry_msgs::Point& p, const geometry_msgs::Quaternion& q) {
  return Pose{p.x, p.y, p.z, q.x, q.y, q.z, q.w};
}
Pose ToPose(const geometry_msgs::Vector3& p, const geometry_msgs::Quaternion& q) {
  return Pose{p.x, p.y, p.z, q.x, q.y, q.z, q.w};
}

std::string JoinSupported() {
  std::string text;
  for (const std::string& e : SupportedImageEncodings()) text += (text.empty() ? "" : ", ") + e;
  return text;
}

}  // namespace

double TopicInfo::RateHz() const {
  if (messages < 2 || !(last_time > first_time)) return 0.0;
  return static_cast<double>(messages - 1) / (last_time - first_time);
}

const TopicInfo* BagSummary::Find(const std::string& topic) const {
  for (const TopicInfo& t : topics) {
    if (t.name == topic) return &t;
  }
  return nullptr;
}

const std::vector<std::string>& SupportedImageEncodings() {
  namespace enc = sensor_msgs::image_encodings;
  static const std::vector<std::string> encodings = {enc::BGR8,        enc::RGB8,        enc::MONO8,
                                                     enc::BGRA8,       enc::RGBA8,       enc::BAYER_RGGB8,
                                                     enc::BAYER_BGGR8, enc::BAYER_GBRG8, enc::BAYER_GRBG8};
  return encodings;
}

struct BagFile::Impl {
  rosbag::Bag bag;

  // Visits the messages of `topic` as `Msg`; faults to `on_fault`.
  // `type` and `alias` (when not empty) are the accepted type names.
  template <typename Msg, typename Visit>
  void ForEach(const fs::path& path, const std::string& topic, const std::string& type, const TimeWindow& window,
               const Visit& visit, const FaultHandler& on_fault, const std::string& alias = "") {
    rosbag::View view(bag, rosbag::TopicQuery(topic), RosTime(window.begin, ros::TIME_MIN),
                      RosTime(window.end, ros::TIME_MAX));
    uint64_t index = 0;
    for (auto it = view.begin(); it != view.end(); ++it, ++index) {
      const rosbag::MessageInstance& m = *it;
      const MessagePlace place{m.getTopic(), Seconds(m.getTime()), index};
      if (m.getDataType() != type && (alias.empty() || m.getDataType() != alias)) {
        throw Error(Where(path, place) + ": is a " + m.getDataType() + ", expected " + type);
      }
      boost::shared_ptr<Msg> msg;
      try {
        msg = m.instantiate<Msg>();
      } catch (const std::exception& e) {
        on_fault(ReadFault{place, e.what()});
        continue;
      }
      if (!msg) {
        throw Error(Where(path, place) + ": its " + type + " definition (md5 " + m.getMD5Sum() +
                    ") differs from ROS 1's (" + ros::message_traits::MD5Sum<Msg>::value() + ")");
      }
      visit(*msg, place);
    }
  }
};

BagFile::BagFile(const fs::path& path) : path_(path), impl_(std::make_unique<Impl>()) {
  RouteConsoleBridgeToLog();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(path.string() + ": no such file");
  try {
    impl_->bag.open(path.string(), rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    const std::string what = e.what();
    if (what.find("version line") != std::string::npos || what.find("Unsupported bag file version") != std::string::npos) {
      throw Error(path.string() + ": not a ROS 1 bag (expected the line '#ROSBAG V2.0' at its start; rosbag: " +
                  what + "). ROS 2 bags (.db3, .mcap) are not read.");
    }
    throw Error(path.string() + ": cannot read the bag's index or a chunk header (rosbag: " + what +
                "): the file is cut short or damaged; a bag cut short while recording has no index, which "
                "'rosbag reindex' rebuilds");
  }
  summary_.path = path;
  summary_.size_bytes = impl_->bag.getSize();
  try {
    rosbag::View all(impl_->bag);
    summary_.messages = all.size();
    if (summary_.messages > 0) {
      summary_.start_time = Seconds(all.getBeginTime());
      summary_.end_time = Seconds(all.getEndTime());
    }
    std::map<std::string, std::string> types;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      auto [it, added] = types.emplace(c->topic, c->datatype);
      if (!added && it->second != c->datatype) it->second += "|" + c->datatype;
    }
    for (const auto& [topic, type] : types) {
      rosbag::View one(impl_->bag, rosbag::TopicQuery(topic));
      TopicInfo t;
      t.name = topic;
      t.type = type;
      t.messages = one.size();
      if (t.messages > 0) {
        t.first_time = Seconds(one.getBeginTime());
        t.last_time = Seconds(one.getEndTime());
      }
      summary_.topics.push_back(t);
    }
  } catch (const rosbag::BagException& e) {
    throw Error(path.string() + ": cannot read the bag's index (rosbag: " + e.what() + ")");
  }
}

BagFile::~BagFile() = default;

uint64_t BagFile::Count(const std::string& topic, const TimeWindow& window) const {
  rosbag::View view(impl_->bag, rosbag::TopicQuery(topic), RosTime(window.begin, ros::TIME_MIN),
                    RosTime(window.end, ros::TIME_MAX));
  return view.size();
}

void BagFile::ForEachOdometry(const std::string& topic, const TimeWindow& window,
                              const std::function<void(const OdometryMessage&, const MessagePlace&)>& visit,
                              const FaultHandler& on_fault) const {
  impl_->ForEach<nav_msgs::Odometry>(
      path_, topic, kOdometryType, window,
      [&](const nav_msgs::Odometry& m, const MessagePlace& place) {
        OdometryMessage o;
        o.stamp = Seconds(m.header.stamp);
        o.frame_id = StripSlash(m.header.frame_id);
        o.child_frame_id = StripSlash(m.child_frame_id);
        o.pose = ToPose(m.pose.pose.position, m.pose.pose.orientation);
        o.vx = m.twist.twist.linear.x;
        o.vy = m.twist.twist.linear.y;
        o.vz = m.twist.twist.linear.z;
        o.wx = m.twist.twist.angular.x;
        o.wy = m.twist.twist.angular.y;
        o.wz = m.twist.twist.angular.z;
        visit(o, place);
      },
      on_fault);
}

void BagFile::ForEachTransform(const std::string& topic, const TimeWindow& window,
                               const std::function<void(const TransformMessage&, const MessagePlace&)>& visit,
                               const FaultHandler& on_fault) const {
  impl_->ForEach<tf2_msgs::TFMessage>(
      path_, topic, kTransformType, window,
      [&](const tf2_msgs::TFMessage& m, const MessagePlace& place) {
        for (const geometry_msgs::TransformStamped& t : m.transforms) {
          TransformMessage o;
          o.stamp = Seconds(t.header.stamp);
          o.parent = StripSlash(t.header.frame_id);
          o.child = StripSlash(t.child_frame_id);
          o.pose = ToPose(t.transform.translation, t.transform.rotation);
          visit(o, place);
        }
      },
      on_fault, kLegacyTransformType);
}

namespace {

// Raw image -> 8-bit BGR through cv_bridge; nullopt-like empty Mat and
// *fault set when the data is inconsistent.
cv::Mat RawToBgr(const sensor_msgs::Image& m, const std::string& where, std::string* fault) {
  const std::vector<std::string>& supported = SupportedImageEncodings();
  if (std::find(supported.begin(), supported.end(), m.encoding) == supported.end()) {
    throw Error(where + ": unsupported image encoding '" + m.encoding + "' (supported: " + JoinSupported() +
                "; or sensor_msgs/CompressedImage in jpeg or png)");
  }
  const uint64_t channels = static_cast<uint64_t>(sensor_msgs::image_encodings::numChannels(m.encoding));
  if (m.width == 0 || m.height == 0 || m.step < m.width * channels ||
      m.data.size() < static_cast<uint64_t>(m.step) * m.height) {
    *fault = "image " + std::to_string(m.width) + "x" + std::to_string(m.height) + " " + m.encoding + ", step " +
             std::to_string(m.step) + ": data has " + std::to_string(m.data.size()) + " bytes, expected step x height";
    return {};
  }
  try {
    return cv_bridge::toCvCopy(m, sensor_msgs::image_encodings::BGR8)->image;
  } catch (const std::exception& e) {
    *fault = std::string("cv_bridge cannot convert it: ") + e.what();
    return {};
  }
}

cv::Mat CompressedToBgr(const sensor_msgs::CompressedImage& m, const std::string& where, std::string* fault) {
  const std::string format = Lower(m.format);
  const bool known = format.empty() || format.find("jpeg") != std::string::npos ||
                     format.find("jpg") != std::string::npos || format.find("png") != std::string::npos;
  if (!known || format.find("compresseddepth") != std::string::npos || format.find("16") != std::string::npos) {
    throw Error(where + ": unsupported compressed image format '" + m.format +
                "' (supported: 8-bit jpeg or png, as image_transport's compressed plugin writes)");
  }
  if (m.data.empty()) {
    *fault = "compressed image has no data";
    return {};
  }
  try {
    cv::Mat bgr = cv_bridge::toCvCopy(m, sensor_msgs::image_encodings::BGR8)->image;
    if (bgr.type() != CV_8UC3) {
      *fault = "decoded to an image of OpenCV type " + std::to_string(bgr.type()) + ", expected 8-bit colour";
      return {};
    }
    return bgr;
  } catch (const std::exception& e) {
    *fault = std::string("does not decode: ") + e.what();
    return {};
  }
}

}  // namespace

void BagFile::ForEachImage(const std::string& topic, const TimeWindow& window,
                           const std::function<void(const ImageMessage&, const MessagePlace&)>& visit,
                           const FaultHandler& on_fault) const {
  const TopicInfo* info = summary_.Find(topic);
  if (info == nullptr) throw Error(path_.string() + ": no topic " + topic);
  if (info->type == kCompressedImageType) {
    impl_->ForEach<sensor_msgs::CompressedImage>(
        path_, topic, kCompressedImageType, window,
        [&](const sensor_msgs::CompressedImage& m, const MessagePlace& place) {
          std::string fault;
          ImageMessage out;
          out.bgr = CompressedToBgr(m, Where(path_, place), &fault);
          if (!fault.empty()) return on_fault(ReadFault{place, fault});
          out.stamp = Seconds(m.header.stamp);
          out.frame_id = m.header.frame_id;
          out.encoding = m.format;
          out.compressed = true;
          visit(out, place);
        },
        on_fault);
    return;
  }
  impl_->ForEach<sensor_msgs::Image>(
      path_, topic, kImageType, window,
      [&](const sensor_msgs::Image& m, const MessagePlace& place) {
        std::string fault;
        ImageMessage out;
        out.bgr = RawToBgr(m, Where(path_, place), &fault);
        if (!fault.empty()) return on_fault(ReadFault{place, fault});
        out.stamp = Seconds(m.header.stamp);
        out.frame_id = m.header.frame_id;
        out.encoding = m.encoding;
        visit(out, place);
      },
      on_fault);
}

}  // namespace org::rosbag_io
