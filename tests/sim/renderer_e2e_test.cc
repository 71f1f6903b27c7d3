// Labels and images from the same rays; results independent of threads.

#include "sim/renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "sim/rig.h"
#include "sim/scene_generator.h"

namespace org::sim {
namespace {

struct Fixture {
  Scene scene;
  CalibrationBundle rig;
  Rigid3 odom_from_camera;
};

Fixture MakeFixture(uint64_t seed, bool magenta_obstacles) {
  SimRng rng(seed);
  SceneGeneratorOptions options;
  Room room = GenerateRoomOf(options, 1, SceneKind::kCorridor, FloorFamily::kWood, rng);
  Fixture f;
  f.scene = std::move(room.scene);
  f.scene.reflection_strength = 0.7;
  f.rig = MakeRigBundle(MakeCamera(200, 120, 1.2, "radtan", rng), BaseFromCamera(0.5, 0.35, 0.0));
  f.odom_from_camera = PlanarPose(room.drive_area.x_min + 0.3, 0, 0) * f.rig.base_from_camera;
  const Eigen::Vector3d ahead = f.odom_from_camera.translation + Eigen::Vector3d(1.3, 0, 0);
  AddObstacle(ObstacleType::kBox, ahead.x(), ahead.y() + 0.15, 0.4, 2, &f.scene, rng);
  AddObstacle(ObstacleType::kStool, ahead.x() + 0.6, ahead.y() - 0.3, 0.1, 3, &f.scene, rng);
  if (magenta_obstacles) {
    for (Shape& s : f.scene.shapes) {
      if (s.label < 2) continue;
      Material m;
      m.base = Color(1.0f, 0.0f, 1.0f);
      m.emission = 1.0f;
      s.material = f.scene.AddMaterial(m);
    }
  }
  f.scene.Build();
  return f;
}

TEST(Renderer, LabelBoundariesAreTheImageBoundaries) {
  // Self-lit magenta obstacles: a pixel is pure magenta exactly where its
  // primary ray hits an obstacle (the floor's mirror mixes in floor colour).
  const Fixture f = MakeFixture(3, true);
  RenderOptions options;
  options.noise_sigma = 0;
  const RenderedView view = RenderView(f.scene, f.rig.camera, f.odom_from_camera, options);
  int obstacle = 0, reflected_magenta_ish = 0;
  for (int y = 0; y < view.label.rows; ++y) {
    for (int x = 0; x < view.label.cols; ++x) {
      const cv::Vec3b p = view.bgr.at<cv::Vec3b>(y, x);
      const bool magenta = p[0] == 255 && p[1] == 0 && p[2] == 255;
      const uint8_t l = view.label.at<uint8_t>(y, x);
      ASSERT_EQ(magenta, l >= 2) << "pixel " << x << "," << y << " label " << int(l);
      obstacle += l >= 2;
      // The obstacles' reflections: floor pixels tinted magenta, still label 1.
      if (l == 1 && p[0] > 2 * p[1] + 20 && p[2] > 2 * p[1] + 20) ++reflected_magenta_ish;
    }
  }
  EXPECT_GT(obstacle, 100);
  EXPECT_GT(reflected_magenta_ish, 20);
}

TEST(Renderer, SameImageWithOneThreadOrMany) {
  const Fixture f = MakeFixture(4, false);
  RenderOptions options;
  options.seed = 99;
  RenderedView one;
  tbb::task_arena single(1);
  single.execute([&] { one = RenderView(f.scene, f.rig.camera, f.odom_from_camera, options); });
  const RenderedView many = RenderView(f.scene, f.rig.camera, f.odom_from_camera, options);
  EXPECT_EQ(cv::norm(one.bgr, many.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(one.label, many.label, cv::NORM_INF), 0.0);
}

TEST(Renderer, ReflectionsNeverChangeLabels) {
  const Fixture f = MakeFixture(5, false);
  RenderOptions with, without;
  without.trace.reflections = false;
  const RenderedView a = RenderView(f.scene, f.rig.camera, f.odom_from_camera, with);
  const RenderedView b = RenderView(f.scene, f.rig.camera, f.odom_from_camera, without);
  EXPECT_EQ(cv::norm(a.label, b.label, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.bgr, b.bgr, cv::NORM_L1), 0.0);  // but the mirror shows
}

// Mean |difference| of horizontally adjacent floor pixels (grey levels).
double FloorRoughness(const RenderedView& v) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < v.label.rows; ++y) {
    for (int x = 0; x + 1 < v.label.cols; ++x) {
      if (v.label.at<uint8_t>(y, x) != 1 || v.label.at<uint8_t>(y, x + 1) != 1) continue;
      const cv::Vec3b a = v.bgr.at<cv::Vec3b>(y, x), b = v.bgr.at<cv::Vec3b>(y, x + 1);
      for (int c = 0; c < 3; ++c) sum += std::abs(int(a[c]) - int(b[c]));
      n += 3;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

TEST(Renderer, GlossyFilterSmoothsOnlyTheFloorsReflection) {
  Fixture f = MakeFixture(6, false);
  f.scene.gloss_roughness = 0.025;
  RenderOptions filtered, raw;
  filtered.noise_sigma = raw.noise_sigma = 0;
  raw.glossy_filter_radius = 0;
  const RenderedView a = RenderView(f.scene, f.rig.camera, f.odom_from_camera, filtered);
  const RenderedView b = RenderView(f.scene, f.rig.camera, f.odom_from_camera, raw);
  EXPECT_EQ(cv::norm(a.label, b.label, cv::NORM_INF), 0.0);
  int floor = 0, changed_off_floor = 0;
  for (int y = 0; y < a.label.rows; ++y) {
    for (int x = 0; x < a.label.cols; ++x) {
      const bool on_floor = a.label.at<uint8_t>(y, x) == 1;
      floor += on_floor;
      if (!on_floor && a.bgr.at<cv::Vec3b>(y, x) != b.bgr.at<cv::Vec3b>(y, x)) ++changed_off_floor;
    }
  }
  EXPECT_GT(floor, 1000);
  EXPECT_EQ(changed_off_floor, 0);
  // One jittered ray per pixel is grainy; the filtered mirror much less so.
  EXPECT_LT(FloorRoughness(a), 0.8 * FloorRoughness(b)) << FloorRoughness(a) << " vs " << FloorRoughness(b);
  // And the filter does not depend on the threads either.
  RenderedView one;
  tbb::task_arena single(1);
  single.execute([&] { one = RenderView(f.scene, f.rig.camera, f.odom_from_camera, filtered); });
  EXPECT_EQ(cv::norm(one.bgr, a.bgr, cv::NORM_INF), 0.0);
}

TEST(Renderer, PerLightShadowTreesGiveTheSameImage) {
  // Scene::shadow_bvh leaves out shapes above each light; shadows must be
  // exactly those of the full tree.
  Fixture f = MakeFixture(7, false);
  ASSERT_EQ(f.scene.shadow_bvh.size(), f.scene.lights.size());
  RenderOptions options;
  const RenderedView a = RenderView(f.scene, f.rig.camera, f.odom_from_camera, options);
  f.scene.shadow_bvh.clear();
  const RenderedView b = RenderView(f.scene, f.rig.camera, f.odom_from_camera, options);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  RenderOptions no_shadows;
  no_shadows.trace.shadows = false;
  const RenderedView c = RenderView(f.scene, f.rig.camera, f.odom_from_camera, no_shadows);
  EXPECT_GT(cv::norm(a.bgr, c.bgr, cv::NORM_L1), 0.0);  // there are shadows to get right
}

TEST(Renderer, CameraEffectsChangeOnlyTheColour) {
  const Fixture f = MakeFixture(8, false);
  RenderOptions plain, dark_corners, all;
  plain.noise_sigma = dark_corners.noise_sigma = 0;
  dark_corners.vignetting = 0.5;
  all.vignetting = 0.3;
  all.defocus_radius_px = 1.0;
  all.shot_noise = 0.002;
  all.white_balance = Eigen::Vector3f(1.1f, 1.0f, 0.9f);
  const RenderedView a = RenderView(f.scene, f.rig.camera, f.odom_from_camera, plain);
  const RenderedView b = RenderView(f.scene, f.rig.camera, f.odom_from_camera, dark_corners);
  const RenderedView c = RenderView(f.scene, f.rig.camera, f.odom_from_camera, all);
  for (const RenderedView* v : {&b, &c}) {
    EXPECT_EQ(cv::norm(a.label, v->label, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.object_ids, v->object_ids, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(a.bgr, v->bgr, cv::NORM_L1), 0.0);
  }
  // Vignetting: the (floor's) bottom corners darker, the principal point as it was.
  const cv::Rect corner(0, a.bgr.rows - 12, 20, 12);
  EXPECT_LT(cv::mean(b.bgr(corner))[1], 0.9 * cv::mean(a.bgr(corner))[1]);
  const cv::Point pp(static_cast<int>(f.rig.camera.cx), static_cast<int>(f.rig.camera.cy));
  EXPECT_NEAR(b.bgr.at<cv::Vec3b>(pp)[1], a.bgr.at<cv::Vec3b>(pp)[1], 1);
  // Still independent of the threads.
  RenderedView one;
  tbb::task_arena single(1);
  single.execute([&] { one = RenderView(f.scene, f.rig.camera, f.odom_from_camera, all); });
  EXPECT_EQ(cv::norm(one.bgr, c.bgr, cv::NORM_INF), 0.0);
}

TEST(RenderOptions, CheckRejectsBadValues) {
  RenderOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.samples_per_axis = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("samples_per_axis"));
  o = RenderOptions();
  o.glossy_filter_radius = -1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("glossy_filter_radius"));
  o = RenderOptions();
  o.vignetting = 1.0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("vignetting"));
  o = RenderOptions();
  o.white_balance = Eigen::Vector3f(1, 0, 1);
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("white_balance"));
}

}  // namespace
}  // namespace org::sim
