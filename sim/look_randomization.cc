#include "sim/look_randomization.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

namespace org::sim {

namespace {

double LogUniform(SimRng& rng, double lo, double hi) {
  if (lo == hi) return lo;
  return std::exp(rng.Uniform(std::log(lo), std::log(hi)));
}

double UniformOrFixed(SimRng& rng, double lo, double hi) { return lo == hi ? lo : rng.Uniform(lo, hi); }

// exp(U(-j, j)), 1 without drawing when j = 0.
float Jitter(SimRng& rng, double j) { return j == 0 ? 1.0f : static_cast<float>(std::exp(rng.Uniform(-j, j))); }

Color ChannelJitter(SimRng& rng, double j) { return Color(Jitter(rng, j), Jitter(rng, j), Jitter(rng, j)); }

}  // namespace

bool LookOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto range = [](double lo, double hi, double min, double max) { return lo >= min && hi >= lo && hi <= max; };
  const bool keep_reflection = reflection_min < 0 && reflection_max < 0;
  if (!keep_reflection && !range(reflection_min, reflection_max, 0, 0.95))
    return fail("need 0 <= reflection_min <= reflection_max <= 0.95 (or both < 0: the room's)");
  if (!(glossy_probability <= 1)) return fail("glossy_probability must be <= 1 (< 0: the room's)");
  if (!range(max_gloss_roughness, max_gloss_roughness, 0, 0.4)) return fail("max_gloss_roughness must be in [0, 0.4]");
  if (!range(floor_color_jitter, floor_color_jitter, 0, 1)) return fail("floor_color_jitter must be in [0, 1]");
  if (!range(floor_scale_jitter, floor_scale_jitter, 0, 1)) return fail("floor_scale_jitter must be in [0, 1]");
  if (!range(light_scale_min, light_scale_max, 0.05, 20)) return fail("need 0.05 <= light_scale_min <= light_scale_max <= 20");
  if (!range(ambient_scale_min, ambient_scale_max, 0.05, 20))
    return fail("need 0.05 <= ambient_scale_min <= ambient_scale_max <= 20");
  if (!range(light_tint, light_tint, 0, 0.5)) return fail("light_tint must be in [0, 0.5]");
  if (!range(exposure_min, exposure_max, 0.05, 20)) return fail("need 0.05 <= exposure_min <= exposure_max <= 20");
  if (!range(exposure_jitter, exposure_jitter, 0, 0.5)) return fail("exposure_jitter must be in [0, 0.5]");
  if (!range(white_balance, white_balance, 0, 1)) return fail("white_balance must be in [0, 1]");
  if (!(vignetting_min >= 0 && vignetting_max >= vignetting_min && vignetting_max < 1))
    return fail("need 0 <= vignetting_min <= vignetting_max < 1");
  if (!range(defocus_min, defocus_max, 0, 32)) return fail("need 0 <= defocus_min <= defocus_max <= 32 px");
  const bool keep_noise = read_noise_min < 0 && read_noise_max < 0;
  if (!keep_noise && !range(read_noise_min, read_noise_max, 0, 50))
    return fail("need 0 <= read_noise_min <= read_noise_max <= 50 (or both < 0: --noise)");
  if (!range(shot_noise_min, shot_noise_max, 0, 1)) return fail("need 0 <= shot_noise_min <= shot_noise_max <= 1");
  const bool no_jpeg = jpeg_quality_min == 0 && jpeg_quality_max == 0;
  if (!no_jpeg && !(jpeg_quality_min >= 1 && jpeg_quality_max >= jpeg_quality_min && jpeg_quality_max <= 100))
    return fail("need 1 <= jpeg_quality_min <= jpeg_quality_max <= 100 (or both 0: no JPEG)");
  if (!range(jpeg_probability, jpeg_probability, 0, 1)) return fail("jpeg_probability must be in [0, 1]");
  return true;
}

bool LookOptions::Any() const {
  return reflection_min >= 0 || reflection_max >= 0 || glossy_probability >= 0 || floor_color_jitter > 0 || floor_scale_jitter > 0 || light_scale_min != 1 || light_scale_max != 1 ||
         ambient_scale_min != 1 || ambient_scale_max != 1 || light_tint > 0 || exposure_min != 1 ||
         exposure_max != 1 || exposure_jitter > 0 || white_balance > 0 || vignetting_max > 0 || defocus_max > 0 ||
         read_noise_min >= 0 || read_noise_max >= 0 || shot_noise_max > 0 || jpeg_quality_max > 0;
}

LookOptions RandomizedLook(int width) {
  LookOptions o;
  o.reflection_min = 0.05;
  o.reflection_max = 0.85;
  o.glossy_probability = 0.5;
  o.max_gloss_roughness = 0.05;
  o.floor_color_jitter = 0.25;
  o.floor_scale_jitter = 0.35;
  o.light_scale_min = 0.5;
  o.light_scale_max = 1.6;
  o.ambient_scale_min = 0.5;
  o.ambient_scale_max = 1.8;
  o.light_tint = 0.15;
  o.exposure_min = 0.6;
  o.exposure_max = 1.5;
  o.exposure_jitter = 0.03;
  o.white_balance = 0.12;
  o.vignetting_min = 0.0;
  o.vignetting_max = 0.45;
  o.defocus_min = 0.0;
  o.defocus_max = 1.2 * width / 640.0;
  o.read_noise_min = 0.5;
  o.read_noise_max = 3.0;
  o.shot_noise_min = 1.0 / 4000;
  o.shot_noise_max = 1.0 / 400;
  o.jpeg_quality_min = 55;
  o.jpeg_quality_max = 95;
  o.jpeg_probability = 0.7;
  return o;
}

nlohmann::json RandomizeFloor(const LookOptions& options, SimRng& rng, Scene* scene) {
  if (options.reflection_min >= 0) {
    scene->reflection_strength = UniformOrFixed(rng, options.reflection_min, options.reflection_max);
  }
  if (options.glossy_probability >= 0) {
    const bool glossy = rng.Bernoulli(options.glossy_probability);
    const double roughness = rng.Uniform(0.3, 1.0) * options.max_gloss_roughness;  // drawn either way
    scene->gloss_roughness = glossy ? roughness : 0.0;
  }
  const Color colour = ChannelJitter(rng, options.floor_color_jitter);
  const float scale = Jitter(rng, options.floor_scale_jitter);
  Material& m = scene->floor;
  m.base = m.base.cwiseProduct(colour).cwiseMin(1.0f);
  m.accent = m.accent.cwiseProduct(colour).cwiseMin(1.0f);
  m.detail = m.detail.cwiseProduct(colour).cwiseMin(1.0f);
  m.scale *= scale;
  return {{"reflection_strength", scene->reflection_strength},
          {"gloss_roughness", scene->gloss_roughness},
          {"color_gains", {colour.x(), colour.y(), colour.z()}},
          {"scale_factor", scale}};
}

SequenceLook DrawSequenceLook(const LookOptions& options, SimRng& rng) {
  SequenceLook look;
  look.light_scale = static_cast<float>(LogUniform(rng, options.light_scale_min, options.light_scale_max));
  look.ambient_scale = static_cast<float>(LogUniform(rng, options.ambient_scale_min, options.ambient_scale_max));
  look.light_tint = static_cast<float>(UniformOrFixed(rng, -options.light_tint, options.light_tint));
  look.exposure = LogUniform(rng, options.exposure_min, options.exposure_max);
  look.white_balance = Eigen::Vector3f(Jitter(rng, options.white_balance), 1.0f, Jitter(rng, options.white_balance));
  look.vignetting = UniformOrFixed(rng, options.vignetting_min, options.vignetting_max);
  look.defocus_radius_px = UniformOrFixed(rng, options.defocus_min, options.defocus_max);
  look.read_noise = options.read_noise_min < 0 ? -1.0 : UniformOrFixed(rng, options.read_noise_min, options.read_noise_max);
  look.shot_noise = options.shot_noise_min > 0 ? LogUniform(rng, options.shot_noise_min, options.shot_noise_max)
                                               : UniformOrFixed(rng, options.shot_noise_min, options.shot_noise_max);
  look.jpeg = options.jpeg_quality_max > 0 && rng.Bernoulli(options.jpeg_probability);
  return look;
}

FrameLook DrawFrameLook(const LookOptions& options, const SequenceLook& look, SimRng& rng) {
  FrameLook frame;
  if (options.exposure_jitter > 0) frame.exposure_factor = std::exp(rng.Normal(0.0, options.exposure_jitter));
  if (look.jpeg) frame.jpeg_quality = rng.UniformInt(options.jpeg_quality_min, options.jpeg_quality_max);
  return frame;
}

void ApplyLook(const SequenceLook& look, Scene* scene) {
  const Color tint(1.0f + look.light_tint, 1.0f, 1.0f - look.light_tint);
  if (look.light_scale != 1.0f || look.light_tint != 0.0f) {
    for (PointLight& l : scene->lights) l.intensity = l.intensity.cwiseProduct(tint) * look.light_scale;
  }
  if (look.ambient_scale != 1.0f) scene->ambient *= look.ambient_scale;
}

void ApplyLook(const SequenceLook& look, const FrameLook& frame, RenderOptions* render) {
  render->exposure *= look.exposure * frame.exposure_factor;
  render->white_balance = render->white_balance.cwiseProduct(look.white_balance);
  render->vignetting = look.vignetting > 0 ? look.vignetting : render->vignetting;
  render->defocus_radius_px = look.defocus_radius_px > 0 ? look.defocus_radius_px : render->defocus_radius_px;
  if (look.read_noise >= 0) render->noise_sigma = look.read_noise;
  render->shot_noise = look.shot_noise > 0 ? look.shot_noise : render->shot_noise;
}

int GlossyFilterRadiusFor(double gloss_roughness) {
  return std::clamp(static_cast<int>(std::ceil(gloss_roughness / 0.012)), 1, 5);
}

nlohmann::json ToJson(const SequenceLook& look) {
  const Eigen::Vector3f& wb = look.white_balance;
  nlohmann::json j = {{"light_scale", look.light_scale},
                      {"ambient_scale", look.ambient_scale},
                      {"light_tint", look.light_tint},
                      {"exposure", look.exposure},
                      {"white_balance", {wb.x(), wb.y(), wb.z()}},
                      {"vignetting", look.vignetting},
                      {"defocus_radius_px", look.defocus_radius_px},
                      {"shot_noise", look.shot_noise},
                      {"jpeg", look.jpeg}};
  if (look.read_noise >= 0) j["read_noise"] = look.read_noise;
  return j;
}

nlohmann::json ToJson(const LookOptions& o) {
  return {{"reflection", {o.reflection_min, o.reflection_max}},
          {"glossy_probability", o.glossy_probability},
          {"max_gloss_roughness", o.max_gloss_roughness},
          {"floor_color_jitter", o.floor_color_jitter},
          {"floor_scale_jitter", o.floor_scale_jitter},
          {"light_scale", {o.light_scale_min, o.light_scale_max}},
          {"ambient_scale", {o.ambient_scale_min, o.ambient_scale_max}},
          {"light_tint", o.light_tint},
          {"exposure", {o.exposure_min, o.exposure_max}},
          {"exposure_jitter", o.exposure_jitter},
          {"white_balance", o.white_balance},
          {"vignetting", {o.vignetting_min, o.vignetting_max}},
          {"defocus_radius_px", {o.defocus_min, o.defocus_max}},
          {"read_noise", {o.read_noise_min, o.read_noise_max}},
          {"shot_noise", {o.shot_noise_min, o.shot_noise_max}},
          {"jpeg_quality", {o.jpeg_quality_min, o.jpeg_quality_max}},
          {"jpeg_probability", o.jpeg_probability}};
}

}  // namespace org::sim
