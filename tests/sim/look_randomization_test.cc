// The randomised look: neutral by default, ranges kept, deterministic, and
// applied to the scene's lights and the render options as documented.

#include "sim/look_randomization.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace org::sim {
namespace {

Scene TwoLightScene() {
  Scene s;
  s.lights.push_back(PointLight{Eigen::Vector3d(0, 0, 3), Color(1.0f, 0.9f, 0.8f), 5.0});
  s.lights.push_back(PointLight{Eigen::Vector3d(2, 0, 3), Color(0.5f, 0.5f, 0.5f), 5.0});
  s.floor.base = Color(0.5f, 0.4f, 0.3f);
  s.floor.scale = 0.4;
  s.reflection_strength = 0.3;
  return s;
}

TEST(LookOptions, DefaultIsNeutralAndChangesNothing) {
  const LookOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  EXPECT_FALSE(o.Any());
  SimRng rng(3);
  Scene scene = TwoLightScene();
  RandomizeFloor(o, rng, &scene);
  const SequenceLook look = DrawSequenceLook(o, rng);
  ApplyLook(look, &scene);
  const Scene original = TwoLightScene();
  EXPECT_EQ(scene.floor.base, original.floor.base);
  EXPECT_EQ(scene.floor.scale, original.floor.scale);
  EXPECT_EQ(scene.reflection_strength, original.reflection_strength);
  EXPECT_EQ(scene.lights[0].intensity, original.lights[0].intensity);
  EXPECT_EQ(scene.ambient, original.ambient);
  RenderOptions render;
  ApplyLook(look, DrawFrameLook(o, look, rng), &render);
  const RenderOptions defaults;
  EXPECT_EQ(render.exposure, defaults.exposure);
  EXPECT_EQ(render.noise_sigma, defaults.noise_sigma);
  EXPECT_EQ(render.white_balance, defaults.white_balance);
  EXPECT_EQ(render.vignetting, 0.0);
  EXPECT_EQ(render.defocus_radius_px, 0.0);
  EXPECT_EQ(render.shot_noise, 0.0);
}

TEST(LookOptions, RandomizedDrawsStayInTheirRanges) {
  const LookOptions o = RandomizedLook(640);
  std::string why;
  ASSERT_TRUE(o.Check(&why)) << why;
  EXPECT_TRUE(o.Any());
  SimRng rng(11);
  int jpeg = 0, glossy = 0;
  for (int i = 0; i < 200; ++i) {
    Scene scene = TwoLightScene();
    RandomizeFloor(o, rng, &scene);
    EXPECT_GE(scene.reflection_strength, 0.05);
    EXPECT_LE(scene.reflection_strength, 0.85);
    EXPECT_LE(scene.gloss_roughness, 0.05);
    glossy += scene.gloss_roughness > 0;
    const SequenceLook look = DrawSequenceLook(o, rng);
    EXPECT_GE(look.exposure, 0.6 - 1e-9);
    EXPECT_LE(look.exposure, 1.5 + 1e-9);
    EXPECT_LE(look.vignetting, 0.45);
    EXPECT_LE(look.defocus_radius_px, 1.2);
    EXPECT_GE(look.read_noise, 0.5);
    EXPECT_LE(look.read_noise, 3.0);
    EXPECT_GE(look.shot_noise, 1.0 / 4000 - 1e-12);
    EXPECT_LE(look.shot_noise, 1.0 / 400 + 1e-12);
    EXPECT_EQ(look.white_balance.y(), 1.0f);
    EXPECT_NEAR(std::log(look.white_balance.x()), 0.0, 0.12 + 1e-6);
    const FrameLook frame = DrawFrameLook(o, look, rng);
    if (look.jpeg) {
      ++jpeg;
      EXPECT_GE(frame.jpeg_quality, 55);
      EXPECT_LE(frame.jpeg_quality, 95);
    } else {
      EXPECT_EQ(frame.jpeg_quality, 0);
    }
  }
  EXPECT_NEAR(jpeg, 140, 30);    // 0.7 of the sequences
  EXPECT_NEAR(glossy, 100, 30);  // half the scenes
  EXPECT_NEAR(RandomizedLook(1920).defocus_max, 3.6, 1e-9);  // scales with the width
}

TEST(LookOptions, SameSeedSameLook) {
  const LookOptions o = RandomizedLook(640);
  SimRng a(5), b(5), c(6);
  EXPECT_EQ(ToJson(DrawSequenceLook(o, a)).dump(), ToJson(DrawSequenceLook(o, b)).dump());
  EXPECT_NE(ToJson(DrawSequenceLook(o, a)).dump(), ToJson(DrawSequenceLook(o, c)).dump());
}

TEST(LookOptions, AppliesToLightsAndRenderOptions) {
  SequenceLook look;
  look.light_scale = 2.0f;
  look.light_tint = 0.1f;
  look.ambient_scale = 0.5f;
  look.exposure = 1.5;
  look.white_balance = Eigen::Vector3f(1.1f, 1.0f, 0.9f);
  look.vignetting = 0.2;
  look.defocus_radius_px = 0.7;
  look.read_noise = 2.5;
  look.shot_noise = 0.001;
  Scene scene = TwoLightScene();
  ApplyLook(look, &scene);
  EXPECT_FLOAT_EQ(scene.lights[0].intensity.x(), 1.0f * 1.1f * 2.0f);
  EXPECT_FLOAT_EQ(scene.lights[0].intensity.y(), 0.9f * 2.0f);
  EXPECT_FLOAT_EQ(scene.lights[0].intensity.z(), 0.8f * 0.9f * 2.0f);
  EXPECT_FLOAT_EQ(scene.ambient.x(), 0.125f);
  RenderOptions render;
  FrameLook frame;
  frame.exposure_factor = 1.1;
  ApplyLook(look, frame, &render);
  EXPECT_DOUBLE_EQ(render.exposure, 1.5 * 1.1);
  EXPECT_EQ(render.white_balance, look.white_balance);
  EXPECT_EQ(render.vignetting, 0.2);
  EXPECT_EQ(render.defocus_radius_px, 0.7);
  EXPECT_EQ(render.noise_sigma, 2.5);
  EXPECT_EQ(render.shot_noise, 0.001);
  std::string why;
  EXPECT_TRUE(render.Check(&why)) << why;
}

TEST(LookOptions, GlossyFilterGrowsWithTheRoughness) {
  EXPECT_EQ(GlossyFilterRadiusFor(0.005), 1);
  EXPECT_EQ(GlossyFilterRadiusFor(0.025), 3);
  EXPECT_EQ(GlossyFilterRadiusFor(0.05), 5);
  EXPECT_EQ(GlossyFilterRadiusFor(0.3), 5);
}

TEST(LookOptions, CheckNamesTheBadKnob) {
  std::string why;
  LookOptions o;
  o.vignetting_max = 1.0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("vignetting"));
  o = LookOptions();
  o.jpeg_quality_min = 80;
  o.jpeg_quality_max = 70;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("jpeg_quality"));
  o = LookOptions();
  o.exposure_min = 2;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("exposure"));
}

}  // namespace
}  // namespace org::sim
