// `org import rosbag` through the command: --help, --list, an import that
// `org dataset check` passes, and the exit codes of its errors (1 for bad
// data, 2 for a choice the user must make), with nothing written.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "tests/capture/rosbag_test_bags.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kT0 = 1600000000.0;

// 64x48 grey ramps at 10 Hz for 1 s, odometry at 50 Hz driving straight at 0.2 m/s.
void WriteBag(const fs::path& path, bool second_camera = false) {
  testing::TestBagWriter bag(path);
  std::vector<uint8_t> image(64 * 48 * 3);
  for (int j = 0; j <= 55; ++j) {
    const double t = 0.02 * j;
    bag.WriteOdometry("/odom", kT0 + t, kT0 + t + 0.002, {0.2 * t, 0, 0}, 0.2, 0);
    if (j % 5 == 1 && j < 50) {
      for (size_t k = 0; k < image.size(); ++k) image[k] = static_cast<uint8_t>(k + j);
      bag.WriteImage("/usb_cam/image_raw", kT0 + t + 0.005, kT0 + t + 0.01, "bgr8", 64, 48, 64 * 3, image);
      if (second_camera) bag.WriteImage("/depth/image_raw", kT0 + t + 0.005, kT0 + t + 0.01, "rgb8", 64, 48, 64 * 3, image);
    }
  }
}

std::string Org(const std::string& args, int* status) {
  std::string output;
  *status = testing::RunCommand(testing::OrgBinary() + " " + args, &output);
  return output;
}

class RosbagImportE2E : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(testing::OrgBinary().empty()) << "ORG_BINARY is not set (run through ctest)"; }
  testing::TestDir dir_;
};

TEST_F(RosbagImportE2E, HelpNamesEveryOption) {
  int status = 0;
  const std::string help = Org("import rosbag --help", &status);
  EXPECT_EQ(status, 0);
  for (const char* flag : {"--list", "--out", "--scene", "--split", "--image-topic", "--odom-topic", "--tf",
                           "--min-travel", "--start", "--duration", "--max-gap", "--skip-corrupt", "--base-frame"}) {
    EXPECT_THAT(help, HasSubstr(flag));
  }
  EXPECT_THAT(Org("--help", &status), HasSubstr("import"));
}

TEST_F(RosbagImportE2E, ListImportAndCheck) {
  const fs::path bag = dir_ / "drive.bag";
  WriteBag(bag);
  int status = 0;
  const std::string list = Org("import rosbag --list " + bag.string(), &status);
  EXPECT_EQ(status, 0) << list;
  EXPECT_THAT(list, ::testing::ContainsRegex("/usb_cam/image_raw +sensor_msgs/Image +10 +10\\.00"));
  EXPECT_THAT(list, ::testing::ContainsRegex("/odom +nav_msgs/Odometry +56 +50\\.00"));

  const fs::path root = dir_ / "root";
  const std::string out = Org("-q import rosbag " + bag.string() + " --out " + root.string() + " --scene 05_Corridor", &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_THAT(out, HasSubstr("-> train/05_Corridor/001: 10 frames, 0 flagged"));
  const Sequence seq = Sequence::Open(root, {"train", "05_Corridor", "001"});
  ASSERT_EQ(seq.size(), 10u);
  EXPECT_NEAR(seq.frames()[0].odometry.odom_from_base.translation.x(), 0.2 * 0.025, 1e-6);
  EXPECT_TRUE(fs::exists(root / "capture/train/05_Corridor/05_Corridor_001_manifest.json"));
  const std::string check = Org("dataset check --no-calibration " + root.string(), &status);
  EXPECT_EQ(status, 0) << check;
  EXPECT_THAT(check, HasSubstr("no problems"));
}

TEST_F(RosbagImportE2E, ErrorsExitNonZeroAndWriteNothing) {
  const fs::path root = dir_ / "root";
  int status = 0;
  WriteBag(dir_ / "two.bag", /*second_camera=*/true);
  std::string out = Org("import rosbag " + (dir_ / "two.bag").string() + " --out " + root.string() + " --scene s", &status);
  EXPECT_EQ(status, 2) << out;
  EXPECT_THAT(out, HasSubstr("2 image topics; name one with --image-topic"));
  EXPECT_THAT(out, HasSubstr("/depth/image_raw (sensor_msgs/Image, 10 messages)"));

  WriteFileAtomic(dir_ / "text.bag", "hello\n");
  out = Org("import rosbag " + (dir_ / "text.bag").string() + " --out " + root.string() + " --scene s", &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_THAT(out, HasSubstr("not a ROS 1 bag"));

  out = Org("import rosbag " + (dir_ / "two.bag").string() + " --scene s", &status);
  EXPECT_EQ(status, 2) << out;
  EXPECT_THAT(out, HasSubstr("--out ROOT is required"));
  EXPECT_FALSE(fs::exists(root));
}

}  // namespace
}  // namespace org
