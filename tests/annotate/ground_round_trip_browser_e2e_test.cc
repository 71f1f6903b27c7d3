// Round trip of the ground pre-calibration (issue 8): two frames rendered by
// sim/ at two robot poses, eight floor points clicked in both on the
// ground-pairs page in a real headless Chromium, ground_pairs.yaml saved,
// then `org calib ground` (RunCalibGroundImpl) on a bundle whose ground was
// deliberately spoiled: it must recover the plane the renderer used.
//
// The "user" clicks where the true floor point shows in each image (the
// projection with the rendered calibration), so the only error is the
// click's own quantisation on the page (about half a screen pixel).

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "annotate/annotate_server.h"
#include "calib/rig_calibration.h"
#include "capture/dataset/ground_pairs.h"
#include "core/calibration_bundle.h"
#include "sim/sim_sequence.h"
#include "tests/support/test_dir.h"
// After Eigen and the project headers: httplib (via these) pulls in <resolv.h>.
#include "tests/annotate/annotate_fixture.h"
#include "tests/annotate/webdriver.h"

namespace org::annotate {
namespace {

namespace fs = std::filesystem;
using testing::WebDriver;

constexpr double kPi = 3.14159265358979323846;

TEST(GroundRoundTrip, PairsMarkedInTheBrowserRecoverTheRenderedPlane) {
  WebDriver driver;
  const std::string error = driver.Start(2400, 1300);  // wide panes: a screen pixel is < 1 image pixel
  ASSERT_TRUE(error.empty()) << error;

  // Two frames 0.5 m apart with a gentle turn, floor markers where the
  // user clicks (so the screenshot shows them).
  sim::SimSequenceSpec spec;
  spec.width = 960;
  spec.height = 540;
  spec.frames = 2;
  spec.step = 0.6;
  spec.yaw_rate = 0.08;
  spec.reflection_strength = 0.3;
  spec.obstacles = {};
  spec.seed = 5;
  const sim::SimSequence probe = [&] {
    sim::SimSequenceSpec s = spec;
    s.frames = 1;
    return sim::RenderSimSequence(s);
  }();
  const Rigid3 start = probe.odom_from_base[0];
  std::vector<Eigen::Vector3d> floor_points;
  for (const double ahead : {1.5, 1.9, 2.4, 3.0}) {
    for (const double side : {-0.45, 0.4}) {
      const Eigen::Vector3d p = start * Eigen::Vector3d(ahead, side + 0.05 * ahead, 0.0);
      floor_points.push_back(p);
      spec.floor_markers.emplace_back(p.x(), p.y());
    }
  }
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  org::testing::TestDir dir;
  const fs::path root = dir / "root";
  const SequenceId id{"train", seq.scene_name, "001"};
  sim::WriteSimSequence(seq, root, id);

  // Where each floor point shows in frames 1 and 2 (distorted pixels, as drawn).
  const CalibrationBundle truth = seq.calibration;
  auto pixel_in = [&](size_t frame, const Eigen::Vector3d& p_in_odom) {
    return truth.camera.Project(seq.OdomFromCamera(frame).Inverse() * p_in_odom);
  };

  GroundPairsSessionOptions session;
  session.root = root;
  session.frame_a = 1;
  session.frame_b = 2;
  AnnotateServerOptions options;
  options.port = 0;
  const auto server = AnnotateServer::ForGroundPairs(session, options);
  server->Start();
  driver.Navigate(server->Url());
  ASSERT_TRUE(driver.WaitFor("window.orgPairs && orgPairs.ready"))
      << driver.Execute("return document.getElementById('status').textContent;");
  auto click = [&](int side, const Eigen::Vector2d& uv) {
    const auto p = driver.Execute("return orgPairs.imageToClient(arguments[0], arguments[1], arguments[2]);",
                                  {side, uv.x(), uv.y()});
    driver.ClickAt(p[0].get<double>(), p[1].get<double>());
  };
  for (const Eigen::Vector3d& p : floor_points) {
    const Eigen::Vector2d a = pixel_in(0, p), b = pixel_in(1, p);
    ASSERT_TRUE(a.x() > 5 && a.y() > 5 && a.x() < spec.width - 5 && a.y() < spec.height - 5) << a.transpose();
    ASSERT_TRUE(b.x() > 5 && b.y() > 5 && b.x() < spec.width - 5 && b.y() < spec.height - 5) << b.transpose();
    click(0, a);
    click(1, b);
  }
  ASSERT_TRUE(driver.WaitFor("orgPairs.errors && orgPairs.errors.length === 8"));
  driver.PressKeys("s");
  ASSERT_TRUE(driver.WaitFor("!orgPairs.saving && orgPairs.savedCount === 1"))
      << driver.Execute("return orgPairs.error;");
  driver.Screenshot(testing::ArtifactsDir() / "ground_round_trip_pairs.png");

  const fs::path pairs_path = root / "ground_pairs.yaml";
  const GroundPairs pairs = GroundPairs::Read(pairs_path);
  ASSERT_EQ(pairs.pairs.size(), floor_points.size());
  for (size_t i = 0; i < floor_points.size(); ++i) {
    EXPECT_LT((pairs.pairs[i].pixel_a - pixel_in(0, floor_points[i])).norm(), 1.0) << "pair " << i;
    EXPECT_LT((pairs.pairs[i].pixel_b - pixel_in(1, floor_points[i])).norm(), 1.0) << "pair " << i;
  }
  ASSERT_TRUE(pairs.pose_a && pairs.pose_b);
  EXPECT_LT((pairs.pose_b->translation - seq.odometry[1].translation).norm(), 1e-6);

  // Spoil the bundle's ground (10 degrees, 30 % too far), then calibrate it back.
  CalibrationBundle spoiled = CalibrationBundle::Read(root / "calibration.yaml");
  const Eigen::Vector3d tilted =
      Eigen::AngleAxisd(10.0 * kPi / 180.0, Eigen::Vector3d::UnitX()) * spoiled.ground.normal;
  spoiled.ground.normal = tilted.normalized();
  spoiled.ground.distance *= 1.3;
  spoiled.Write(root / "calibration.yaml");

  calib::CalibGroundOptions calib_options;
  calib_options.pairs = pairs_path;
  calib_options.calibration = root / "calibration.yaml";
  calib_options.report_dir = dir / "ground_report";
  calib_options.quiet = true;
  const calib::CalibGroundResult result = calib::RunCalibGroundImpl(calib_options);
  const CalibrationBundle recovered = CalibrationBundle::Read(root / "calibration.yaml");
  const double angle_deg =
      std::acos(std::clamp(recovered.ground.normal.dot(truth.ground.normal), -1.0, 1.0)) * 180.0 / kPi;
  std::printf("%s\nnormal off by %.3f deg, d off by %.2f mm\n", result.summary.c_str(), angle_deg,
              1e3 * (recovered.ground.distance - truth.ground.distance));
  EXPECT_LT(angle_deg, 0.5) << result.summary;
  EXPECT_NEAR(recovered.ground.distance, truth.ground.distance, 0.02 * truth.ground.distance) << result.summary;
}

}  // namespace
}  // namespace org::annotate
