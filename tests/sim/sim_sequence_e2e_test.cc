// Geometry and label checks of the in-process sequence renderer.

#include "sim/sim_sequence.h"

#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "tests/support/test_dir.h"

namespace org::sim {
namespace {

// Centroid of the pixels close to magenta (marker colour), or (-1, -1).
Eigen::Vector2d MarkerCentroid(const cv::Mat& bgr) {
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (p[0] > 200 && p[2] > 200 && p[1] < 60) sx += x, sy += y, n += 1;
    }
  }
  return n > 0 ? Eigen::Vector2d(sx / n, sy / n) : Eigen::Vector2d(-1, -1);
}

SimSequenceSpec MarkerSpec() {
  SimSequenceSpec spec;
  spec.width = 320;
  spec.height = 180;
  spec.frames = 6;
  spec.step = 0.08;
  spec.yaw_rate = 0.03;
  spec.obstacles = {};
  spec.render.noise_sigma = 0;
  spec.render.trace.reflections = false;  // the marker colour stays pure
  spec.render.trace.shadows = false;
  spec.marker_radius = 0.03;
  return spec;
}

TEST(SimSequence, FloorMarkerProjectsWhereRenderedEveryFrame) {
  SimSequenceSpec spec = MarkerSpec();
  // Marker 2.2 m ahead and a little to the left of the start; the room's
  // drive area starts at x_min + 0.3, which we read from a first render.
  SimSequence probe = RenderSimSequence([&] { SimSequenceSpec s = spec; s.frames = 1; return s; }());
  const Eigen::Vector3d start = probe.odom_from_base[0].translation;
  spec.floor_markers = {Eigen::Vector2d(start.x() + 1.6, start.y() + 0.15)};
  const SimSequence seq = RenderSimSequence(spec);
  const Eigen::Vector3d marker(spec.floor_markers[0].x(), spec.floor_markers[0].y(), 0);
  for (size_t i = 0; i < seq.images.size(); ++i) {
    const Rigid3 cam_from_odom = seq.OdomFromCamera(i).Inverse();
    const Eigen::Vector2d expected = seq.calibration.camera.Project(cam_from_odom * marker);
    const Eigen::Vector2d found = MarkerCentroid(seq.images[i]);
    if (const char* debug = std::getenv("ORG_SIM_DEBUG_DIR")) {
      cv::imwrite(std::string(debug) + "/marker_" + std::to_string(i) + ".png", seq.images[i]);
    }
    ASSERT_GE(found.x(), 0) << "frame " << i << ": marker not visible, expected at " << expected.transpose();
    EXPECT_LT((found - expected).norm(), 0.5) << "frame " << i;
  }
}

TEST(SimSequence, WrittenCalibrationAndOdometryProjectMarker) {
  testing::TestDir dir;
  SimSequenceSpec spec = MarkerSpec();
  spec.distortion = "radtan";
  SimSequence probe = RenderSimSequence([&] { SimSequenceSpec s = spec; s.frames = 1; return s; }());
  const Eigen::Vector3d start = probe.odom_from_base[0].translation;
  spec.floor_markers = {Eigen::Vector2d(start.x() + 1.8, start.y() - 0.2)};
  const SimSequence seq = RenderSimSequence(spec);
  const SequenceId id{"test", seq.scene_name, "001"};
  WriteSimSequence(seq, dir.path(), id);
  // Read back only what is on disk.
  const CalibrationBundle calib = CalibrationBundle::Read(dir / "calibration.yaml");
  const Sequence disk = Sequence::Open(dir.path(), id);
  ASSERT_EQ(disk.size(), seq.images.size());
  const Eigen::Vector3d marker(spec.floor_markers[0].x(), spec.floor_markers[0].y(), 0);
  for (size_t i = 0; i < disk.size(); ++i) {
    const Rigid3 odom_from_cam = disk.frames()[i].odometry.odom_from_base * calib.base_from_camera;
    const Eigen::Vector2d expected = calib.camera.Project(odom_from_cam.Inverse() * marker);
    const Eigen::Vector2d found = MarkerCentroid(disk.ReadImage(i));
    ASSERT_GE(found.x(), 0) << "frame " << i;
    EXPECT_LT((found - expected).norm(), 0.5) << "frame " << i;
    // The floor plane of the bundle contains the marker.
    EXPECT_NEAR(calib.ground.HeightOf(odom_from_cam.Inverse() * marker), 0.0, 1e-9);
  }
}

TEST(SimSequence, ObstaclePixelsAreTheObstacleItself) {
  SimSequenceSpec spec;
  spec.frames = 3;
  spec.reflection_strength = 0.7;
  spec.obstacles = {ObstacleType::kBox, ObstacleType::kStool};
  const SimSequence seq = RenderSimSequence(spec);
  ASSERT_EQ(seq.obstacles.size(), 2u);
  int obstacle_pixels = 0;
  for (size_t i = 0; i < seq.images.size(); ++i) {
    const cv::Mat& label = seq.labels[i];
    // Re-trace the label's pixels: an obstacle label must be where the
    // primary ray hits that obstacle's shapes, never where the floor shows it.
    const CameraRays rays(seq.calibration.camera);
    const Rigid3 w = seq.OdomFromCamera(i);
    for (int y = 0; y < label.rows; ++y) {
      for (int x = 0; x < label.cols; ++x) {
        const int l = label.at<uint8_t>(y, x);
        if (l < 2) continue;
        ++obstacle_pixels;
        const Ray ray{w.translation, w.rotation * rays.At(x, y)};
        auto hit = seq.scene.bvh.Closest(seq.scene.shapes, ray, 1e-6, 1e9);
        ASSERT_TRUE(hit.has_value());
        ASSERT_EQ(seq.scene.shapes[hit->shape].label, l);
        // Hit point above the floor, i.e. not a reflection.
        ASSERT_GT((ray.origin + hit->hit.t * ray.direction).z(), -1e-9);
      }
    }
  }
  EXPECT_GT(obstacle_pixels, 50);
}

TEST(SimSequence, SeedFixesTheBytesAndNamesTheScene) {
  SimSequenceSpec spec;
  spec.width = 96;
  spec.height = 54;
  spec.frames = 2;
  spec.seed = 10;
  const SimSequence a = RenderSimSequence(spec), b = RenderSimSequence(spec);
  spec.seed = 11;
  const SimSequence c = RenderSimSequence(spec);
  EXPECT_EQ(cv::norm(a.images[1], b.images[1], cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.images[1], c.images[1], cv::NORM_L1), 0.0);
  EXPECT_EQ(a.scene_name, "11_Corridor_Tiles");
  EXPECT_NE(a.scene_name, c.scene_name);
  spec.scene_number = 100;
  std::string why;
  EXPECT_FALSE(spec.Check(&why));
}

}  // namespace
}  // namespace org::sim
