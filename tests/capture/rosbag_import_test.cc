// `org import rosbag` (capture/rosbag/rosbag_import.h) on small bags written
// with the rosbag API (tests/capture/rosbag_test_bags.h): 64x48 images at
// 10 Hz, odometry at 50 Hz on a curved path whose heading crosses +-pi, the
// image stamps 7 ms off the odometry's. The ORG files are compared with what
// went in: image bytes decoded equal, poses at the image stamps within 1e-6
// of the linear / shortest-arc interpolation of the samples around them,
// flagged frames where the odometry has a gap; `dataset check` passes them.

#include "capture/rosbag/rosbag_import.h"

#include <cmath>
#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/dataset/dataset_check.h"
#include "capture/dataset/sequence.h"
#include "capture/diff_drive_odometry.h"
#include "capture/rosbag/rosbag_list.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/rigid3.h"
#include "tests/capture/rosbag_test_bags.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::BagPose2;
using testing::ErrorOf;
using testing::TestBagWriter;

constexpr double kT0 = 1700000000.0;  // stamps at Unix times, as robots record them
constexpr int kWidth = 64, kHeight = 48;
constexpr double kLatency = 0.003;    // bag (receipt) time after the header stamp
const std::string kCamera = "/camera/image_raw";
const std::string kOdom = "/odom";

// The base's path (t from the bag's start): curved, heading through +-pi.
BagPose2 TruePose(double t) { return {0.4 * t + 0.05 * std::sin(2 * t), 0.1 * t * t, 2.9 + 0.8 * t}; }

struct Scenario {
  std::string encoding = "bgr8";  // raw encodings, or "png" / "jpeg" (CompressedImage)
  std::string compression = "none";
  uint32_t chunk_threshold = 768 * 1024;
  int images = 20;                 // at 10 Hz from 7 ms
  double odom_end = 2.0;           // odometry at 50 Hz on [0, odom_end]
  double gap_begin = 0, gap_end = 0;  // odometry left out on [gap_begin, gap_end)
  bool tf = false;                 // odometry as /tf (odom -> base_footprint), not /odom
  bool second_camera = false;      // also images on /camera2/image_raw
};

struct Written {
  std::vector<double> image_stamps;
  std::vector<cv::Mat> expected_bgr;  // what the importer must write
  std::vector<double> odom_stamps;
  std::vector<BagPose2> odom_poses;
};

cv::Mat Noise(int frame) {
  cv::Mat bgr(kHeight, kWidth, CV_8UC3);
  cv::RNG rng(1234 + frame);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  return bgr;
}

std::vector<uint8_t> Bytes(const cv::Mat& m) {
  CV_Assert(m.isContinuous());
  return std::vector<uint8_t>(m.data, m.data + m.total() * m.elemSize());
}

// Writes image `frame` in the scenario's encoding; returns the BGR image the importer must produce.
cv::Mat WriteImage(TestBagWriter* bag, const std::string& topic, const std::string& encoding, int frame, double stamp) {
  const cv::Mat bgr = Noise(frame);
  const double bag_time = stamp + kLatency;
  if (encoding == "png" || encoding == "jpeg") {
    std::vector<uint8_t> data;
    cv::imencode(encoding == "png" ? ".png" : ".jpg", bgr, data);
    bag->WriteCompressedImage(topic, stamp, bag_time, encoding == "png" ? "bgr8; png compressed bgr8" : "jpeg", data);
    return encoding == "png" ? bgr : cv::imdecode(data, cv::IMREAD_COLOR);
  }
  if (encoding == "rgb8") {
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    bag->WriteImage(topic, stamp, bag_time, encoding, kWidth, kHeight, kWidth * 3, Bytes(rgb));
    return bgr;
  }
  if (encoding == "mono8") {
    cv::Mat grey, back;
    cv::extractChannel(bgr, grey, 1);
    cv::cvtColor(grey, back, cv::COLOR_GRAY2BGR);
    bag->WriteImage(topic, stamp, bag_time, encoding, kWidth, kHeight, kWidth, Bytes(grey));
    return back;
  }
  if (encoding == "mono16") {
    bag->WriteImage(topic, stamp, bag_time, encoding, kWidth, kHeight, kWidth * 2,
                    std::vector<uint8_t>(kWidth * kHeight * 2, 7));
    return {};
  }
  // bgr8, with rows padded to show that the step is honoured.
  const int step = kWidth * 3 + 4;
  std::vector<uint8_t> data(step * kHeight, 0xEE);
  for (int r = 0; r < kHeight; ++r) std::copy(bgr.ptr(r), bgr.ptr(r) + kWidth * 3, data.begin() + r * step);
  bag->WriteImage(topic, stamp, bag_time, encoding, kWidth, kHeight, step, data);
  return bgr;
}

void WriteOdometry(TestBagWriter* bag, const Scenario& s, double t, Written* w) {
  const BagPose2 p = TruePose(t);
  const double stamp = kT0 + t;
  if (s.tf) {
    // The robot's tree as robot_state_publisher and the base driver send it.
    bag->WriteTransforms("/tf", stamp, stamp + kLatency,
                         {{"odom", "base_footprint", p}, {"base_footprint", "base_link", {0, 0, 0}, 0.01}});
    bag->WriteTransforms("/tf", stamp, stamp + kLatency + 0.0005, {{"base_link", "camera_link", {0.1, 0, 0}, 0.3}});
  } else {
    bag->WriteOdometry(kOdom, stamp, stamp + kLatency, p, 0.4, 0.8);
  }
  w->odom_stamps.push_back(stamp);
  w->odom_poses.push_back(p);
}

Written WriteBag(const fs::path& path, const Scenario& s) {
  TestBagWriter bag(path, s.compression, s.chunk_threshold);
  Written w;
  const int odom_samples = static_cast<int>(std::lround(s.odom_end / 0.02)) + 1;
  int next_image = 0;
  for (int j = 0; j < odom_samples; ++j) {
    const double t = 0.02 * j;
    // Images whose stamp comes before this odometry sample, in bag time order.
    while (next_image < s.images && 0.1 * next_image + 0.007 < t) {
      const double stamp = kT0 + 0.1 * next_image + 0.007;
      w.image_stamps.push_back(stamp);
      w.expected_bgr.push_back(WriteImage(&bag, kCamera, s.encoding, next_image, stamp));
      if (s.second_camera) WriteImage(&bag, "/camera2/image_raw", s.encoding, next_image, stamp);
      ++next_image;
    }
    if (t >= s.gap_begin && t < s.gap_end) continue;
    WriteOdometry(&bag, s, t, &w);
  }
  for (; next_image < s.images; ++next_image) {  // images after the odometry ended
    const double stamp = kT0 + 0.1 * next_image + 0.007;
    w.image_stamps.push_back(stamp);
    w.expected_bgr.push_back(WriteImage(&bag, kCamera, s.encoding, next_image, stamp));
  }
  bag.Close();
  return w;
}

// The pose the samples around `t` give: linear position, shortest-arc heading.
BagPose2 InterpolatedTruth(const Written& w, double t) {
  const auto it = std::lower_bound(w.odom_stamps.begin(), w.odom_stamps.end(), t);
  EXPECT_TRUE(it != w.odom_stamps.begin() && it != w.odom_stamps.end()) << "no samples around " << t;
  const size_t b = it - w.odom_stamps.begin(), a = b - 1;
  const double alpha = (t - w.odom_stamps[a]) / (w.odom_stamps[b] - w.odom_stamps[a]);
  const BagPose2& pa = w.odom_poses[a];
  const BagPose2& pb = w.odom_poses[b];
  return {pa.x + alpha * (pb.x - pa.x), pa.y + alpha * (pb.y - pa.y), pa.yaw + alpha * WrapAngle(pb.yaw - pa.yaw)};
}

// The written sequence holds exactly the images `frames` (indices into w), with their stamps and poses.
void ExpectSequenceMatches(const fs::path& root, const SequenceId& id, const Written& w, const std::vector<int>& frames) {
  const Sequence seq = Sequence::Open(root, id);
  ASSERT_EQ(seq.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const int k = frames[i];
    const Frame& f = seq.frames()[i];
    const cv::Mat image = seq.ReadImage(i);
    ASSERT_EQ(image.size(), cv::Size(kWidth, kHeight));
    EXPECT_EQ(cv::norm(image, w.expected_bgr[k], cv::NORM_INF), 0) << "frame " << i + 1;
    ASSERT_TRUE(f.timestamp.has_value());
    EXPECT_NEAR(f.timestamp->image_time, w.image_stamps[k], 1e-6);
    EXPECT_NEAR(f.timestamp->odometry_time, w.image_stamps[k], 1e-6);
    EXPECT_NEAR(f.odometry.time, w.image_stamps[k], 1e-6);
    const BagPose2 truth = InterpolatedTruth(w, f.timestamp->image_time);
    const Eigen::Vector3d& p = f.odometry.odom_from_base.translation;
    EXPECT_NEAR(p.x(), truth.x, 1e-6) << "frame " << i + 1;
    EXPECT_NEAR(p.y(), truth.y, 1e-6) << "frame " << i + 1;
    EXPECT_NEAR(WrapAngle(YawOf(f.odometry.odom_from_base.rotation) - truth.yaw), 0.0, 1e-6) << "frame " << i + 1;
  }
}

std::vector<int> Range(int from, int to) {
  std::vector<int> v;
  for (int i = from; i < to; ++i) v.push_back(i);
  return v;
}

nlohmann::json ReadManifest(const fs::path& path) { return nlohmann::json::parse(ReadTextFile(path)); }

// Every file under `dir` (relative), to show that nothing was written.
std::vector<std::string> Files(const fs::path& dir) {
  std::vector<std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) files.push_back(fs::relative(e.path(), dir).string());
  std::sort(files.begin(), files.end());
  return files;
}

class RosbagImportTest : public ::testing::Test {
 protected:
  RosbagImportOptions Options(std::vector<fs::path> bags) const {
    RosbagImportOptions o;
    o.bags = std::move(bags);
    o.root = root_;
    o.scene = "01_Lab";
    o.progress.quiet = true;
    return o;
  }
  void ExpectDatasetCheckPasses() const {
    DatasetCheckOptions check;
    check.require_calibration = false;
    check.progress.quiet = true;
    const DatasetCheckReport report = RunDatasetCheckImpl({root_}, check);
    EXPECT_TRUE(report.ok()) << ::testing::PrintToString(report.problems);
  }
  testing::TestDir dir_;
  fs::path root_ = dir_.path() / "root";
};

const SequenceId kFirst{"train", "01_Lab", "001"};
const SequenceId kSecond{"train", "01_Lab", "002"};

TEST_F(RosbagImportTest, RawBgrImagesAndInterpolatedPoses) {
  const fs::path bag = dir_ / "raw.bag";
  const Written w = WriteBag(bag, {});
  const RosbagImportSummary s = RunRosbagImportImpl(Options({bag}));
  ASSERT_EQ(s.bags.size(), 1u);
  EXPECT_EQ(s.bags[0].id, kFirst);
  EXPECT_EQ(s.bags[0].frames_written, 20u);
  EXPECT_EQ(s.bags[0].frames_flagged, 0u);
  ExpectSequenceMatches(root_, kFirst, w, Range(0, 20));
  ExpectDatasetCheckPasses();

  const nlohmann::json m = ReadManifest(root_ / "capture/train/01_Lab/01_Lab_001_manifest.json");
  EXPECT_EQ(m["source"]["bag"], fs::absolute(bag).lexically_normal().string());
  EXPECT_EQ(m["topics"]["image"]["topic"], kCamera);
  EXPECT_EQ(m["topics"]["image"]["type"], "sensor_msgs/Image");
  EXPECT_EQ(m["topics"]["image"]["messages"], 20);
  EXPECT_EQ(m["topics"]["image"]["encodings"], nlohmann::json::array({"bgr8"}));
  EXPECT_EQ(m["topics"]["odometry"]["topic"], kOdom);
  EXPECT_EQ(m["topics"]["odometry"]["messages"], 101);
  EXPECT_EQ(m["topics"]["odometry"]["child_frame_id"], "base_footprint");
  EXPECT_NEAR(m["topics"]["odometry"]["median_period_s"].get<double>(), 0.02, 1e-6);
  EXPECT_NEAR(m["synchronisation"]["max_gap_s"].get<double>(), 0.08, 1e-6);
  EXPECT_EQ(m["counters"]["frames_written"], 20);
  EXPECT_EQ(m["counters"]["frames_flagged_no_odometry"], 0);
  EXPECT_TRUE(m["odometry_gaps"].empty());
  EXPECT_FALSE(fs::exists(root_ / (".org-import-" + std::to_string(::getpid()))));
}

TEST_F(RosbagImportTest, CompressedPngAndJpegDecodeEqual) {
  Scenario png;
  png.encoding = "png";
  png.compression = "lz4";
  Scenario jpeg;
  jpeg.encoding = "jpeg";
  jpeg.compression = "bz2";
  const Written wp = WriteBag(dir_ / "png.bag", png);
  const Written wj = WriteBag(dir_ / "jpeg.bag", jpeg);
  RunRosbagImportImpl(Options({dir_ / "png.bag", dir_ / "jpeg.bag"}));
  ExpectSequenceMatches(root_, kFirst, wp, Range(0, 20));
  ExpectSequenceMatches(root_, kSecond, wj, Range(0, 20));
  ExpectDatasetCheckPasses();
  EXPECT_EQ(ReadManifest(root_ / "capture/train/01_Lab/01_Lab_002_manifest.json")["topics"]["image"]["type"],
            "sensor_msgs/CompressedImage");
}

TEST_F(RosbagImportTest, RgbAndMonoConvertedToBgr) {
  Scenario rgb;
  rgb.encoding = "rgb8";
  Scenario mono;
  mono.encoding = "mono8";
  const Written wr = WriteBag(dir_ / "rgb.bag", rgb);
  const Written wm = WriteBag(dir_ / "mono.bag", mono);
  RunRosbagImportImpl(Options({dir_ / "rgb.bag", dir_ / "mono.bag"}));
  ExpectSequenceMatches(root_, kFirst, wr, Range(0, 20));
  ExpectSequenceMatches(root_, kSecond, wm, Range(0, 20));
}

TEST_F(RosbagImportTest, BayerDemosaicedToColour) {
  // An RGGB mosaic of one colour (B 40, G 120, R 200) demosaics to that colour.
  const fs::path bag = dir_ / "bayer.bag";
  {
    TestBagWriter w(bag);
    std::vector<uint8_t> mosaic(kWidth * kHeight);
    for (int r = 0; r < kHeight; ++r)
      for (int c = 0; c < kWidth; ++c) mosaic[r * kWidth + c] = (r % 2 == 0) ? (c % 2 == 0 ? 200 : 120) : (c % 2 == 0 ? 120 : 40);
    for (int j = 0; j <= 10; ++j) w.WriteOdometry(kOdom, kT0 + 0.02 * j, kT0 + 0.02 * j, TruePose(0.02 * j));
    for (int i = 0; i < 3; ++i) w.WriteImage(kCamera, kT0 + 0.05 + 0.05 * i, kT0 + 0.06 + 0.05 * i, "bayer_rggb8", kWidth, kHeight, kWidth, mosaic);
  }
  RunRosbagImportImpl(Options({bag}));
  const Sequence seq = Sequence::Open(root_, kFirst);
  ASSERT_EQ(seq.size(), 3u);
  const cv::Mat image = seq.ReadImage(0);
  const cv::Vec3b centre = image.at<cv::Vec3b>(kHeight / 2, kWidth / 2);
  EXPECT_NEAR(centre[0], 40, 2);
  EXPECT_NEAR(centre[1], 120, 2);
  EXPECT_NEAR(centre[2], 200, 2);
}

TEST_F(RosbagImportTest, OdometryAtTheImageStampsGivesThePosesAsIs) {
  // As a renderer writes a sequence: one odometry message per image, same stamp, 10 Hz.
  const fs::path bag = dir_ / "rendered.bag";
  Written w;
  {
    TestBagWriter writer(bag);
    for (int i = 0; i < 12; ++i) {
      const double stamp = kT0 + 0.1 * i;
      const BagPose2 p = TruePose(0.1 * i);
      writer.WriteOdometry(kOdom, stamp, stamp, p, 0, 0, "odom", "base_link");
      w.expected_bgr.push_back(WriteImage(&writer, kCamera, "rgb8", i, stamp));
      w.image_stamps.push_back(stamp);
      w.odom_stamps.push_back(stamp);
      w.odom_poses.push_back(p);
    }
  }
  const RosbagImportSummary s = RunRosbagImportImpl(Options({bag}));
  EXPECT_EQ(s.bags[0].frames_written, 12u);
  const Sequence seq = Sequence::Open(root_, kFirst);
  ASSERT_EQ(seq.size(), 12u);
  for (size_t i = 0; i < seq.size(); ++i) {
    EXPECT_EQ(cv::norm(seq.ReadImage(i), w.expected_bgr[i], cv::NORM_INF), 0);
    EXPECT_NEAR(seq.frames()[i].odometry.odom_from_base.translation.x(), w.odom_poses[i].x, 1e-6);
    EXPECT_NEAR(seq.frames()[i].odometry.odom_from_base.translation.y(), w.odom_poses[i].y, 1e-6);
    EXPECT_NEAR(WrapAngle(YawOf(seq.frames()[i].odometry.odom_from_base.rotation) - w.odom_poses[i].yaw), 0, 1e-6);
  }
  EXPECT_NEAR(ReadManifest(root_ / "capture/train/01_Lab/01_Lab_001_manifest.json")["synchronisation"]["max_gap_s"].get<double>(),
              0.4, 1e-5);
}

TEST_F(RosbagImportTest, TfOdomToBaseFootprint) {
  Scenario s;
  s.tf = true;
  const Written w = WriteBag(dir_ / "tf.bag", s);
  RosbagImportOptions o = Options({dir_ / "tf.bag"});
  // Without --tf the bag has no Odometry topic: the error says so.
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(o); }), HasSubstr("no odometry topic"));
  o.tf = true;
  RunRosbagImportImpl(o);
  ExpectSequenceMatches(root_, kFirst, w, Range(0, 20));
  const nlohmann::json m = ReadManifest(root_ / "capture/train/01_Lab/01_Lab_001_manifest.json");
  EXPECT_EQ(m["topics"]["odometry"]["topic"], "/tf");
  EXPECT_EQ(m["topics"]["odometry"]["source"], "tf");
  EXPECT_EQ(m["topics"]["odometry"]["child_frame_id"], "base_footprint");
  EXPECT_EQ(m["topics"]["odometry"]["samples"], 101);
  // A base frame the tree lacks: the error lists the transforms it has.
  o.base_frame = "base_nowhere";
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(o); }), HasSubstr("base_link -> camera_link"));
}

TEST_F(RosbagImportTest, OdometryGapFramesFlaggedAndCounted) {
  Scenario s;
  s.gap_begin = 0.8;  // samples 0.80 .. 1.18 missing: images at 0.807 .. 1.107 have none within 0.08 s after
  s.gap_end = 1.2;
  const Written w = WriteBag(dir_ / "gap.bag", s);
  const RosbagImportSummary summary = RunRosbagImportImpl(Options({dir_ / "gap.bag"}));
  EXPECT_EQ(summary.bags[0].frames_written, 16u);
  EXPECT_EQ(summary.bags[0].frames_flagged, 4u);
  std::vector<int> kept = Range(0, 8);
  for (int i = 12; i < 20; ++i) kept.push_back(i);
  ExpectSequenceMatches(root_, kFirst, w, kept);
  ExpectDatasetCheckPasses();
  const nlohmann::json m = ReadManifest(root_ / "capture/train/01_Lab/01_Lab_001_manifest.json");
  EXPECT_EQ(m["counters"]["frames_in_odometry_gap"], 4);
  ASSERT_EQ(m["odometry_gaps"].size(), 1u);
  EXPECT_NEAR(m["odometry_gaps"][0]["start"].get<double>(), kT0 + 0.78, 1e-6);
  EXPECT_NEAR(m["odometry_gaps"][0]["end"].get<double>(), kT0 + 1.2, 1e-6);
  EXPECT_EQ(m["odometry_gaps"][0]["frames_flagged"], 4);
  ASSERT_EQ(m["flagged_frames"].size(), 4u);
  EXPECT_NEAR(m["flagged_frames"][0]["image_time"].get<double>(), kT0 + 0.807, 1e-6);
  EXPECT_THAT(m["flagged_frames"][0]["reason"].get<std::string>(), HasSubstr("odometry gap"));
}

TEST_F(RosbagImportTest, StartDurationAndMinTravel) {
  const Written w = WriteBag(dir_ / "raw.bag", {});
  RosbagImportOptions o = Options({dir_ / "raw.bag"});
  o.start_s = 0.5;     // the bag starts at the first odometry's receipt (3 ms); images arrive at 0.1 k + 10 ms
  o.duration_s = 0.5;  // images 5..9
  RunRosbagImportImpl(o);
  ExpectSequenceMatches(root_, kFirst, w, Range(5, 10));
  o.start_s = 0;
  o.duration_s = 0;
  o.min_travel_m = 0.1;
  const RosbagImportSummary s = RunRosbagImportImpl(o);
  EXPECT_EQ(s.bags[0].id, kSecond);
  EXPECT_GT(s.bags[0].frames_skipped_min_travel, 0u);
  const Sequence seq = Sequence::Open(root_, kSecond);
  EXPECT_EQ(seq.size() + s.bags[0].frames_skipped_min_travel, 20u);
  for (size_t i = 1; i < seq.size(); ++i) {
    const Eigen::Vector3d d =
        seq.frames()[i].odometry.odom_from_base.translation - seq.frames()[i - 1].odometry.odom_from_base.translation;
    EXPECT_GE(d.head<2>().norm(), 0.1);
  }
}

TEST_F(RosbagImportTest, NotABagWritesNothing) {
  WriteFileAtomic(dir_ / "notes.bag", "these are my notes, not a bag\n");
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(Options({dir_ / "notes.bag"})); }),
              ::testing::AllOf(HasSubstr("notes.bag"), HasSubstr("not a ROS 1 bag")));
  EXPECT_FALSE(fs::exists(root_));
  // A bag cut short while recording (no index at its end).
  WriteBag(dir_ / "raw.bag", {});
  const std::string bytes = ReadTextFile(dir_ / "raw.bag");
  WriteFileAtomic(dir_ / "cut.bag", bytes.substr(0, bytes.size() / 2));
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(Options({dir_ / "cut.bag"})); }),
              ::testing::AllOf(HasSubstr("cut.bag: cannot read the bag's index"), HasSubstr("rosbag reindex")));
  EXPECT_FALSE(fs::exists(root_));
}

// Flips 64 bytes of `path` from `offset` on.
void Damage(const fs::path& path, size_t offset) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  std::vector<char> data((std::istreambuf_iterator<char>(f)), {});
  ASSERT_LE(offset + 64, data.size());
  for (size_t k = offset; k < offset + 64; ++k) data[k] ^= 0x5a;
  f.seekp(0);
  f.write(data.data(), static_cast<std::streamsize>(data.size()));
}

// Where the compressed data of the n-th chunk lies: chunk records carry the
// header field "compression=bz2", and their data follows the header (< 100
// bytes); a chunk holding one 9 KB image is much longer than 200 bytes.
size_t InsideChunkData(const fs::path& path, int n) {
  const std::string data = ReadTextFile(path);
  size_t at = 0;
  for (int i = 0; i <= n; ++i) at = data.find("compression=bz2", at + 1);
  EXPECT_NE(at, std::string::npos);
  return at + 200;
}

TEST_F(RosbagImportTest, CorruptChunkSaysWhereAndSkipCorruptGoesOn) {
  Scenario s;
  s.compression = "bz2";
  s.chunk_threshold = 4096;  // one image per chunk
  WriteBag(dir_ / "bad.bag", s);
  Damage(dir_ / "bad.bag", InsideChunkData(dir_ / "bad.bag", 8));
  RosbagImportOptions o = Options({dir_ / "good.bag", dir_ / "bad.bag"});
  WriteBag(dir_ / "good.bag", {});
  const std::string error = ErrorOf([&] { RunRosbagImportImpl(o); });
  EXPECT_THAT(error, ::testing::AllOf(HasSubstr("bad.bag: topic"), HasSubstr("bag time"), HasSubstr("unreadable"),
                                      HasSubstr("--skip-corrupt")));
  EXPECT_FALSE(fs::exists(root_)) << "the good bag before it must not be written either";

  o.skip_corrupt = true;
  const RosbagImportSummary summary = RunRosbagImportImpl(o);
  ASSERT_EQ(summary.bags.size(), 2u);
  const RosbagImportResult& r = summary.bags[1];
  EXPECT_GT(r.corrupt_messages, 0u);
  EXPECT_GT(r.frames_written, 10u);
  const nlohmann::json m = ReadManifest(r.manifest_path);
  ASSERT_FALSE(m["corrupt"].empty());
  EXPECT_EQ(m["counters"]["corrupt_messages"], r.corrupt_messages);
  const uint64_t read = m["counters"]["images_read"].get<uint64_t>();
  EXPECT_LT(read, 20u) << "the corrupt chunk's image cannot be read";
  EXPECT_EQ(r.frames_written + r.frames_flagged, read);
  ExpectDatasetCheckPasses();
}

TEST_F(RosbagImportTest, DamagedChunkHeaderIsAnError) {
  Scenario s;
  s.compression = "bz2";
  s.chunk_threshold = 4096;
  WriteBag(dir_ / "bad.bag", s);
  Damage(dir_ / "bad.bag", InsideChunkData(dir_ / "bad.bag", 8) - 200 - 40);
  RosbagImportOptions o = Options({dir_ / "bad.bag"});
  o.skip_corrupt = true;
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(o); }),
              ::testing::AllOf(HasSubstr("bad.bag: cannot read the bag's index or a chunk header"), HasSubstr("damaged")));
  EXPECT_FALSE(fs::exists(root_));
}

TEST_F(RosbagImportTest, UnsupportedEncodingWritesNothing) {
  Scenario s;
  s.encoding = "mono16";
  WriteBag(dir_ / "depth.bag", s);
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(Options({dir_ / "depth.bag"})); }),
              ::testing::AllOf(HasSubstr("depth.bag: topic /camera/image_raw, message 1"),
                               HasSubstr("unsupported image encoding 'mono16'"), HasSubstr("bgr8")));
  EXPECT_FALSE(fs::exists(root_));
}

TEST_F(RosbagImportTest, MissingAndAmbiguousTopicsAreUsageErrors) {
  Scenario s;
  s.second_camera = true;
  WriteBag(dir_ / "two.bag", s);
  RosbagImportOptions o = Options({dir_ / "two.bag"});
  try {
    RunRosbagImportImpl(o);
    ADD_FAILURE() << "two image topics were not refused";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), ::testing::AllOf(HasSubstr("2 image topics; name one with --image-topic"),
                                           HasSubstr("/camera/image_raw (sensor_msgs/Image, 20 messages)"),
                                           HasSubstr("/camera2/image_raw")));
  }
  o.image_topic = "/nope";
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(o); }),
              ::testing::AllOf(HasSubstr("no topic /nope (--image-topic)"), HasSubstr("/odom (nav_msgs/Odometry")));
  o.image_topic = kOdom;
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(o); }), HasSubstr("is a nav_msgs/Odometry"));
  EXPECT_FALSE(fs::exists(root_));
  o.image_topic = "/camera2/image_raw";
  EXPECT_EQ(RunRosbagImportImpl(o).bags[0].frames_written, 20u);
}

TEST_F(RosbagImportTest, OdometryStoppingBeforeTheImagesIsAnError) {
  Scenario s;
  s.odom_end = 1.0;  // images run to 1.907 s
  const Written w = WriteBag(dir_ / "short.bag", s);
  RosbagImportOptions o = Options({dir_ / "short.bag"});
  const std::string error = ErrorOf([&] { RunRosbagImportImpl(o); });
  EXPECT_THAT(error, ::testing::AllOf(HasSubstr("odometry on /odom stops"), HasSubstr("images on /camera/image_raw come after it"),
                                      HasSubstr("--duration")));
  EXPECT_FALSE(fs::exists(root_));
  // Cut where it says: frames up to the odometry's end are imported.
  o.duration_s = 0.99;
  RunRosbagImportImpl(o);
  ExpectSequenceMatches(root_, kFirst, w, Range(0, 10));
}

TEST_F(RosbagImportTest, ExistingSequencesAreKept) {
  const Written w = WriteBag(dir_ / "raw.bag", {});
  RunRosbagImportImpl(Options({dir_ / "raw.bag"}));
  const std::vector<std::string> before = Files(root_);
  WriteFileAtomic(dir_ / "notes.bag", "not a bag");
  EXPECT_THAT(ErrorOf([&] { RunRosbagImportImpl(Options({dir_ / "raw.bag", dir_ / "notes.bag"})); }),
              HasSubstr("not a ROS 1 bag"));
  EXPECT_EQ(Files(root_), before);
  RunRosbagImportImpl(Options({dir_ / "raw.bag"}));
  ExpectSequenceMatches(root_, kFirst, w, Range(0, 20));
  ExpectSequenceMatches(root_, kSecond, w, Range(0, 20));
}

TEST_F(RosbagImportTest, ListShowsTopicsTypesCountsAndRates) {
  WriteBag(dir_ / "raw.bag", {});
  const std::string text = RunRosbagListImpl({dir_ / "raw.bag"});
  EXPECT_THAT(text, HasSubstr("raw.bag"));
  EXPECT_THAT(text, HasSubstr("121 messages, 2 topics"));
  EXPECT_THAT(text, ::testing::ContainsRegex("/camera/image_raw +sensor_msgs/Image +20 +10\\.00 +0\\.007 +1\\.907 +image"));
  EXPECT_THAT(text, ::testing::ContainsRegex("/odom +nav_msgs/Odometry +101 +50\\.00 .* odometry"));
  EXPECT_THAT(ErrorOf([&] { RunRosbagListImpl({dir_ / "missing.bag"}); }), HasSubstr("missing.bag: no such file"));
}

}  // namespace
}  // namespace org
