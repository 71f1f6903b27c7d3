#include "calib/bundle_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/calib/rig_synthetic.h"

namespace org::calib {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(BundleReport, ACameraOnlyBundleNamesWhatIsMissingAndWhoWritesIt) {
  CalibrationBundle b;
  b.camera = testing::SyntheticCamera();
  b.has_extrinsics = false;
  b.has_ground = false;
  YAML::Node entry;
  entry["tool"] = "org calib intrinsics 1.0";
  entry["input"] = "views/";
  entry["views_used"] = 25;
  entry["sigma"]["fx"] = 0.25;
  b.AddProvenance("intrinsics", entry);
  const std::string s = DescribeBundle(b, "c.yaml");
  EXPECT_THAT(s, HasSubstr("fx 500.000 +- 0.250"));
  EXPECT_THAT(s, HasSubstr("measured by: org calib intrinsics 1.0"));
  EXPECT_THAT(s, HasSubstr("T_base_camera: missing"));
  EXPECT_THAT(s, HasSubstr("`org calib odom-camera` writes it"));
  EXPECT_THAT(s, HasSubstr("ground: missing"));
  EXPECT_THAT(s, HasSubstr("incomplete"));
}

TEST(BundleReport, SaysWhatIsAssumed) {
  const testing::SyntheticRig rig;
  CalibrationBundle b;
  b.camera = rig.camera;
  b.base_from_camera = rig.BaseFromCamera();
  b.ground = GroundPlaneFromExtrinsics(b.base_from_camera);
  YAML::Node oc;
  oc["tool"] = "org 1.0 calib odom-camera";
  oc["camera_height_source"] = "from --camera-height (assumed, e.g. a tape measure)";
  oc["ground"] = "derived from T_base_camera (the floor is the base's z = 0 plane)";
  oc["results"]["sigma_yaw_pitch_roll_deg"].push_back(0.05);
  oc["results"]["sigma_yaw_pitch_roll_deg"].push_back(0.01);
  oc["results"]["sigma_yaw_pitch_roll_deg"].push_back(0.02);
  b.AddProvenance("odom_camera", oc);
  std::string s = DescribeBundle(b, "c.yaml");
  EXPECT_THAT(s, HasSubstr("yaw 2.000 deg +- 0.050 deg"));
  EXPECT_THAT(s, HasSubstr("tape measure"));
  EXPECT_THAT(s, HasSubstr("derived from T_base_camera"));
  EXPECT_THAT(s, HasSubstr("odometry: missing (optional)"));
  EXPECT_THAT(s, HasSubstr("complete"));
  EXPECT_THAT(s, Not(HasSubstr("incomplete")));
  // A ground given a height by hand.
  YAML::Node g;
  g["tool"] = "org 1.0 calib ground";
  g["results"]["distance_from_motion"] = false;
  g["results"]["normal_sigma_deg"] = 0.2;
  b.AddProvenance("ground", g);
  s = DescribeBundle(b, "c.yaml");
  EXPECT_THAT(s, HasSubstr("+- 0.200 deg"));
  EXPECT_THAT(s, HasSubstr("was given (--camera-height"));
}

}  // namespace
}  // namespace org::calib
