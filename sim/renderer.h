#pragma once

// Renders one camera view of a Scene: an 8-bit BGR image, an 8-bit label
// image and a 16-bit object-id image (Scene's header) made from the same
// primary rays.
//
// Camera: org::CameraModel (pinhole, radtan or equidistant). The ray of
// pixel (u, v) is CameraModel::Unproject((u, v)) in the camera frame (x
// right, y down, z forward), so the distortion written in calibration.yaml
// is exactly the one rendered; pixel centres are integer coordinates
// (formats.md s.1). world_from_camera = odom_from_base * base_from_camera.
//
// Colour: linear RGB from TraceRay, [lens blur, defocus, vignetting, shot
// noise, white balance when asked], times `exposure`, gamma 1/2.2, plus
// sensor noise N(0, noise_sigma) in 8-bit units hashed from (seed, pixel),
// so the image does not depend on thread scheduling. With
// samples_per_axis = n > 1 the colour averages an n x n grid of sub-pixel
// rays (calibration boards, where corner accuracy matters), refined on
// edges with edge_samples_per_axis; the label then
// comes from the centre ray only and is not pixel-exact at edges, so the
// dataset renderer keeps n = 1 (one ray per pixel for both).
// Glossy floors: one jittered reflected ray per pixel, its colour averaged
// with the neighbours' as RenderOptions::glossy_filter_radius says (the
// floor's own shading and the label stay per pixel).
// Rows are rendered in parallel (TBB); the result is the same for any
// number of threads.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera_model.h"
#include "core/rigid3.h"
#include "sim/ray_tracer.h"
#include "sim/scene.h"

namespace org::sim {

struct RenderOptions {
  TraceOptions trace;
  // Sub-pixel rays per axis for the colour (1 = one ray per pixel).
  int samples_per_axis = 1;
  // Edge refinement (0 = none): a pixel an edge crosses is averaged over
  // edge_samples_per_axis^2 rays, so edges get a fine box filter at the cost
  // of the few pixels they cross. With samples_per_axis > 1 a pixel whose
  // samples differ by more than edge_threshold (linear colour, any channel)
  // is refined; with one ray per pixel, a pixel that differs that much from
  // one of its 4 neighbours (a second pass; the label stays the centre ray's).
  int edge_samples_per_axis = 0;
  float edge_threshold = 0.02f;
  // Glossy floors (Scene::gloss_roughness > 0), one ray per pixel: the
  // reflected colour of a floor pixel is the mean over the floor pixels of
  // its (2r + 1)^2 neighbourhood whose reflected rays are about as long
  // (relative difference <= glossy_filter_depth_tolerance), so one jittered
  // ray per pixel looks like (2r + 1)^2 of them, and the reflection of a
  // near thing (an obstacle's contact) does not bleed into that of the far
  // wall. 0 = off (each pixel keeps its own glossy_samples rays).
  int glossy_filter_radius = 1;
  double glossy_filter_depth_tolerance = 0.15;
  // Lens blur: Gaussian of this sigma (px) on the linear colour (0 = none).
  double blur_sigma_px = 0.0;
  // Multiplies the linear colour before gamma.
  double exposure = 1.0;
  // Gaussian sensor noise in 8-bit grey levels (0 = none).
  double noise_sigma = 1.0;
  // Camera effects on the linear colour (sim/camera_effects.h), in this
  // order after the blur; all off by default (then the image is exactly as
  // without them). Lens defocus: disc radius (px, 0 = none).
  double defocus_radius_px = 0.0;
  // Vignetting: the corner farthest from the principal point is this much
  // darker (0 = none, < 1).
  double vignetting = 0.0;
  // Shot noise: variance per unit of exposed linear signal (0 = none; e.g.
  // 1/1000 for a 1000-photon full well), keyed on the frame's seed.
  double shot_noise = 0.0;
  // White balance gains on linear R, G, B (1, 1, 1 = none).
  Eigen::Vector3f white_balance = Eigen::Vector3f::Ones();
  // Seed of the per-frame noise and glossy jitter.
  uint64_t seed = 0;

  bool Check(std::string* why) const;
};

// Unit ray directions (camera frame) through every pixel centre, cached per
// camera: unprojecting a distorted camera is an iterative solve per pixel.
class CameraRays {
 public:
  explicit CameraRays(const CameraModel& camera);
  const Eigen::Vector3d& At(int x, int y) const { return rays_[static_cast<size_t>(y) * width_ + x]; }
  const CameraModel& camera() const { return camera_; }

 private:
  CameraModel camera_;
  int width_ = 0;
  std::vector<Eigen::Vector3d> rays_;
};

struct RenderedView {
  cv::Mat bgr;    // CV_8UC3
  cv::Mat label;  // CV_8UC1: 0 background, 1 floor, >= 2 obstacle id
  // CV_16UC1: 0 nothing hit, 1 floor, >= 2 one id per object (Scene::ObjectIdOf),
  // the same in every frame of a scene (capture/dataset/object_ids.h).
  cv::Mat object_ids;
  cv::Mat depth;  // CV_32FC1: distance along the primary ray (m), inf where nothing
};

// Renders `scene` (Build() must have been called). `rays` may be null (then
// they are computed); it must belong to `camera` when given.
RenderedView RenderView(const Scene& scene, const CameraModel& camera, const Rigid3& world_from_camera,
                        const RenderOptions& options, const CameraRays* rays = nullptr);

// Linear colour -> 8-bit with gamma 1/2.2 (no noise).
uint8_t ToByte(float linear);

}  // namespace org::sim
