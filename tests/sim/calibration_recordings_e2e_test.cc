// Calibration recordings: what is written agrees with the ground truth.

#include "sim/calibration_recordings.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/dataset/calibration_target.h"
#include "capture/dataset/ground_pairs.h"
#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/ground_homography.h"
#include "tests/support/test_dir.h"

namespace org::sim {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(SimCalibIntrinsics, CheckerboardCornersAreWhereTheTruthSays) {
  testing::TestDir dir;
  CheckerboardParams p;
  p.target_cols = 6;
  p.target_rows = 5;
  p.row_spacing = p.col_spacing = 0.04;
  CalibrationTarget::Checkerboard(p).Write(dir / "target.yaml");
  SimCalibIntrinsicsOptions o;
  o.target = dir / "target.yaml";
  o.out = dir / "rec";
  o.views = 3;
  o.width = 320;
  o.height = 240;
  o.samples_per_axis = 2;
  o.progress.quiet = true;
  SimulateCalibIntrinsics(o);
  const nlohmann::json truth = ReadJson(dir / "rec" / "ground_truth.json");
  ASSERT_EQ(truth["views"].size(), 3u);
  EXPECT_EQ(truth["camera"]["model"], "pinhole-radtan");
  for (const auto& view : truth["views"]) {
    const cv::Mat image = cv::imread((dir / "rec" / view["image"].get<std::string>()).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty());
    std::vector<cv::Point2f> found;
    ASSERT_TRUE(cv::findChessboardCorners(image, cv::Size(6, 5), found));
    cv::cornerSubPix(image, found, cv::Size(4, 4), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    ASSERT_EQ(view["corners"].size(), found.size());
    double sum = 0;
    for (const auto& c : view["corners"]) {
      const cv::Point2f truth_px(c[1].get<float>(), c[2].get<float>());
      double best = 1e9;
      for (const auto& f : found) best = std::min(best, static_cast<double>(cv::norm(f - truth_px)));
      sum += best;
    }
    EXPECT_LT(sum / found.size(), 0.3);
  }
}

TEST(SimGroundPairs, PairsFollowTheFloorHomographyOfTheWrittenCalibration) {
  testing::TestDir dir;
  SimGroundPairsOptions o;
  o.out = dir / "pairs";
  o.points = 8;
  o.pixel_noise = 0.0;
  o.width = 320;
  o.height = 180;
  SimulateGroundPairs(o);
  const GroundPairs pairs = GroundPairs::Read(dir / "pairs" / "ground_pairs.yaml");
  ASSERT_EQ(pairs.pairs.size(), 8u);
  ASSERT_TRUE(pairs.pose_a && pairs.pose_b);
  EXPECT_TRUE(std::filesystem::exists(pairs.image_a));
  const CalibrationBundle calib = CalibrationBundle::Read(dir / "pairs" / "calibration.yaml");
  // H maps frame b's undistorted pixels to frame a's.
  const Eigen::Matrix3d H = GroundHomographyFromOdometry(calib.camera.K(), *pairs.pose_b, *pairs.pose_a,
                                                         calib.base_from_camera, calib.ground);
  for (const GroundPointPair& pair : pairs.pairs) {
    EXPECT_LT((ApplyHomography(H, pair.pixel_b) - pair.pixel_a).norm(), 1e-6);
  }
  const nlohmann::json truth = ReadJson(dir / "pairs" / "ground_truth.json");
  EXPECT_NEAR(truth["ground"]["distance"].get<double>(), calib.ground.distance, 1e-12);
}

// A small, quick calib-odom recording's options: an AprilGrid of n x n
// 10 cm tags written to DIR/target.yaml, no anti-aliasing, no spins, into
// DIR/drive.
SimCalibOdomOptions SmallCalibOdom(const testing::TestDir& dir, int tags, int width, int height, int frames) {
  AprilgridParams p;
  p.tag_cols = p.tag_rows = tags;
  p.tag_size = 0.1;
  CalibrationTarget::Aprilgrid(p).Write(dir / "target.yaml");
  SimCalibOdomOptions o;
  o.target = dir / "target.yaml";
  o.out = dir / "drive";
  o.frames = frames;
  o.spins = 0;
  o.edge_samples_per_axis = 0;
  o.width = width;
  o.height = height;
  o.progress.quiet = true;
  return o;
}

TEST(SimCalibOdom, WritesAnOrgSequenceThatSeesTheBoard) {
  testing::TestDir dir;
  const SimCalibOdomOptions o = SmallCalibOdom(dir, 4, 200, 150, 16);
  SimulateCalibOdom(o);
  const Sequence seq = Sequence::Open(dir / "drive", SequenceId{"train", "00_CalibDrive", "001"});
  EXPECT_EQ(seq.size(), 16u);
  const nlohmann::json truth = ReadJson(dir / "drive" / "ground_truth.json");
  EXPECT_GT(truth["frames_with_whole_board"].get<int>(), 4);
  EXPECT_EQ(truth["T_base_camera"]["rotation"].size(), 9u);
  const CalibrationBundle nominal = CalibrationBundle::Read(dir / "drive" / "calibration.yaml");
  EXPECT_NEAR(nominal.ground.distance, truth["camera_height"].get<double>(), 1e-12);
  // The drive keeps the whole board in view and turns both ways about its bearing.
  EXPECT_GE(truth["frames_with_whole_board"].get<int>(), 13);
  double yaw_min = 1e9, yaw_max = -1e9;
  for (const auto& p : truth["poses"]) {
    yaw_min = std::min(yaw_min, p[4].get<double>());
    yaw_max = std::max(yaw_max, p[4].get<double>());
  }
  const double yaw0 = truth["poses"][0][4].get<double>();
  EXPECT_LT(yaw_min, yaw0 - 0.05);
  EXPECT_GT(yaw_max, yaw0 + 0.05);

  // Wheel angles: one row per image, in order; integrated with the nominal
  // wheels (the arc model) they give the written odometry.
  const std::filesystem::path wheels_path =
      dir / "drive" / "odometry" / "train" / "00_CalibDrive" / "00_CalibDrive_001_wheels.txt";
  EXPECT_EQ(truth["wheel_angles_file"].get<std::string>(), "odometry/train/00_CalibDrive/00_CalibDrive_001_wheels.txt");
  std::ifstream in(wheels_path);
  ASSERT_TRUE(in.good()) << wheels_path;
  std::vector<Eigen::Vector2d> angles;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    double t, l, r;
    ASSERT_TRUE(static_cast<bool>(fields >> name >> t >> l >> r)) << line;
    EXPECT_EQ(name, seq.frames()[angles.size()].name);
    angles.emplace_back(l, r);
  }
  ASSERT_EQ(angles.size(), seq.size());
  const WheelOdometryParams w = *nominal.odometry;
  double x = seq.frames()[0].odometry.odom_from_base.translation.x();
  double y = seq.frames()[0].odometry.odom_from_base.translation.y();
  double th = truth["poses"][0][4].get<double>();
  for (size_t i = 1; i < angles.size(); ++i) {
    const Eigen::Vector2d d = angles[i] - angles[i - 1];
    const double ds = 0.5 * (w.wheel_radius_left * d.x() + w.wheel_radius_right * d.y());
    const double dth = (w.wheel_radius_right * d.y() - w.wheel_radius_left * d.x()) / w.wheel_base;
    const double half = 0.5 * dth, sinc = std::abs(half) < 1e-9 ? 1.0 : std::sin(half) / half;
    x += ds * sinc * std::cos(th + half);
    y += ds * sinc * std::sin(th + half);
    th += dth;
    const Eigen::Vector3d written = seq.frames()[i].odometry.odom_from_base.translation;
    EXPECT_NEAR(written.x(), x, 1e-5) << i;
    EXPECT_NEAR(written.y(), y, 1e-5) << i;
  }
}

// The spins: whole turns in place after the first swings, left then right,
// each exactly 2 pi, the position unchanged; the board is out of view for
// most of each. Too many spins for the frames are refused.
TEST(SimCalibOdom, SpinsTurnWholeCirclesInPlace) {
  testing::TestDir dir;
  SimCalibOdomOptions o = SmallCalibOdom(dir, 3, 96, 72, 2 * 21 + 48);
  o.spins = 2;
  o.spin_rate = 3.0;  // 0.3 rad per frame: 21 frames per spin
  SimulateCalibOdom(o);
  const nlohmann::json truth = ReadJson(dir / "drive" / "ground_truth.json");
  EXPECT_EQ(truth["spins"].get<int>(), 2);
  const auto& poses = truth["poses"];
  ASSERT_EQ(poses.size(), 90u);
  // The swings take 24 frames (a quarter of the 48, at least one swing).
  const int start = 24;
  const double yaw0 = poses[start][4].get<double>();
  EXPECT_NEAR(poses[start + 21][4].get<double>(), yaw0 + 2 * M_PI, 1e-9);
  EXPECT_NEAR(poses[start + 42][4].get<double>(), yaw0, 1e-9);
  int out_of_view = 0;
  for (int k = start; k <= start + 42; ++k) {
    EXPECT_NEAR(poses[k][2].get<double>(), poses[start][2].get<double>(), 1e-9) << k;
    EXPECT_NEAR(poses[k][3].get<double>(), poses[start][3].get<double>(), 1e-9) << k;
    out_of_view += poses[k][5].get<bool>() ? 0 : 1;
  }
  EXPECT_GT(out_of_view, 30);

  SimCalibOdomOptions bad = o;
  bad.frames = 2 * 21 + 47;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("at least 48"), std::string::npos) << why;
}

}  // namespace
}  // namespace org::sim
