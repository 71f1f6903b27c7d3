#pragma once

// Randomised look of rendered datasets (domain randomisation, issue 15
// item 3): so that a detector trained on the sim's images also works on
// images of other renderers and of real cameras, `org sim dataset` can vary
// what the renderer does not vary by itself: the floor's colour and texture
// scale, the lights' level and colour, the exposure, and the camera (white
// balance, vignetting, defocus, read and shot noise, JPEG compression).
// The floor's reflection strength and gloss blur, which SceneGeneratorOptions
// draws with the room, can be drawn again here (so that the room stays the
// same).
//
// Every knob is neutral by default (the rendering is then byte for byte the
// one without this file). Draws come from their own generators, seeded from
// the dataset seed and the scene / sequence, so turning the look on changes
// nothing else (rooms, paths, obstacles stay the same) and the same options
// give the same bytes. Per scene: the floor. Per sequence: lights, exposure
// level, the camera's effects. Per frame: exposure jitter, JPEG quality.
//
// Draws: "log-uniform in [a, b]" is exp(U(ln a, ln b)); a knob with min ==
// max takes that value without drawing. RandomizedLook() gives the ranges
// `--randomize-look` uses (each documented below as "randomised: ...").

#include <cstdint>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "sim/renderer.h"
#include "sim/sampling.h"
#include "sim/scene.h"

namespace org::sim {

struct LookOptions {
  // Per scene. Floor reflection strength drawn again, uniform in min..max
  // (< 0: keep the room's; randomised: 0.05-0.85); whether the floor is
  // glossy drawn again with this probability (< 0: keep; randomised 0.5),
  // its roughness then U(0.3, 1) x max_gloss_roughness (rad; randomised 0.05).
  double reflection_min = -1.0, reflection_max = -1.0;
  double glossy_probability = -1.0;
  double max_gloss_roughness = 0.05;
  // Per scene. Floor base, accent and detail colours times exp(U(-j, j))
  // per channel (randomised: 0.25), and the texture's feature size (tile
  // edge, plank width, vein scale) times exp(U(-j, j)) (randomised: 0.35).
  double floor_color_jitter = 0.0;
  double floor_scale_jitter = 0.0;
  // Per sequence. Every point light's intensity and the ambient light times
  // a log-uniform factor (randomised: 0.5-1.6 and 0.5-1.8); the lights'
  // colour temperature: red times (1 + t), blue times (1 - t), t ~ U(-x, x)
  // (randomised: 0.15).
  double light_scale_min = 1.0, light_scale_max = 1.0;
  double ambient_scale_min = 1.0, ambient_scale_max = 1.0;
  double light_tint = 0.0;
  // Exposure: log-uniform per sequence (randomised: 0.6-1.5), times
  // exp(N(0, jitter)) per frame, auto exposure hunting (randomised: 0.03).
  double exposure_min = 1.0, exposure_max = 1.0;
  double exposure_jitter = 0.0;
  // White balance: red and blue gains exp(U(-x, x)), green 1 (randomised: 0.12).
  double white_balance = 0.0;
  // Vignetting (corner darkening, [0, 1)), uniform (randomised: 0-0.45).
  double vignetting_min = 0.0, vignetting_max = 0.0;
  // Defocus disc radius (px), uniform (randomised: 0-1.2 px per 640 px of width).
  double defocus_min = 0.0, defocus_max = 0.0;
  // Read noise (grey levels, std), uniform; < 0 keeps RenderOptions::noise_sigma
  // (randomised: 0.5-3).
  double read_noise_min = -1.0, read_noise_max = -1.0;
  // Shot noise k (variance per unit linear signal), log-uniform when min > 0,
  // else uniform (randomised: 1/4000-1/400).
  double shot_noise_min = 0.0, shot_noise_max = 0.0;
  // Per frame. JPEG round trip at a quality drawn uniformly in min..max
  // (0 = none), for a share `jpeg_probability` of the sequences
  // (randomised: 55-95, 0.7).
  int jpeg_quality_min = 0, jpeg_quality_max = 0;
  double jpeg_probability = 1.0;

  bool Check(std::string* why) const;
  // Whether any knob differs from its neutral value.
  bool Any() const;
};

// The `--randomize-look` ranges for images `width` px wide.
LookOptions RandomizedLook(int width);

// What was drawn for one sequence (neutral = nothing changes).
struct SequenceLook {
  float light_scale = 1.0f;
  float ambient_scale = 1.0f;
  float light_tint = 0.0f;
  double exposure = 1.0;
  Eigen::Vector3f white_balance = Eigen::Vector3f::Ones();  // RGB
  double vignetting = 0.0;
  double defocus_radius_px = 0.0;
  double read_noise = -1.0;  // < 0: keep the render options'
  double shot_noise = 0.0;
  bool jpeg = false;
};

// What was drawn for one frame.
struct FrameLook {
  double exposure_factor = 1.0;
  int jpeg_quality = 0;  // 0 = none
};

// The floor's per-scene change (in place); returns what was drawn as JSON.
nlohmann::json RandomizeFloor(const LookOptions& options, SimRng& rng, Scene* scene);
SequenceLook DrawSequenceLook(const LookOptions& options, SimRng& rng);
FrameLook DrawFrameLook(const LookOptions& options, const SequenceLook& look, SimRng& rng);
// Lights and ambient of the sequence's scene copy.
void ApplyLook(const SequenceLook& look, Scene* scene);
// Exposure, camera effects and noise of one frame's render options.
void ApplyLook(const SequenceLook& look, const FrameLook& frame, RenderOptions* render);
// The glossy filter radius (RenderOptions::glossy_filter_radius) a randomised
// look uses for a floor of this roughness: one jittered ray per pixel is
// grainy at large roughness, so the filter grows with it,
// clamp(ceil(roughness / 0.012), 1, 5) (0.025 rad -> 3, 0.05 rad -> 5).
int GlossyFilterRadiusFor(double gloss_roughness);
nlohmann::json ToJson(const SequenceLook& look);
nlohmann::json ToJson(const LookOptions& options);

}  // namespace org::sim
