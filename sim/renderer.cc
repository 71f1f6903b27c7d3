#include "sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "sim/camera_effects.h"
#include "sim/sampling.h"

namespace org::sim {

bool RenderOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (samples_per_axis < 1 || samples_per_axis > 8) return fail("samples_per_axis must be in 1..8");
  if (edge_samples_per_axis < 0 || edge_samples_per_axis > 32) return fail("edge_samples_per_axis must be in 0..32");
  if (!(edge_threshold >= 0)) return fail("edge_threshold must be >= 0");
  if (!(exposure > 0)) return fail("exposure must be > 0");
  if (!(blur_sigma_px >= 0)) return fail("blur_sigma_px must be >= 0");
  if (!(noise_sigma >= 0)) return fail("noise_sigma must be >= 0");
  if (!(defocus_radius_px >= 0 && defocus_radius_px <= 64)) return fail("defocus_radius_px must be in [0, 64]");
  if (!(vignetting >= 0 && vignetting < 1)) return fail("vignetting must be in [0, 1)");
  if (!(shot_noise >= 0 && shot_noise <= 1)) return fail("shot_noise must be in [0, 1]");
  if (!((white_balance.array() > 0).all() && (white_balance.array() < 10).all()))
    return fail("white_balance gains must be in (0, 10)");
  if (trace.glossy_samples < 1) return fail("glossy_samples must be >= 1");
  if (glossy_filter_radius < 0 || glossy_filter_radius > 8) return fail("glossy_filter_radius must be in 0..8");
  if (!(glossy_filter_depth_tolerance >= 0)) return fail("glossy_filter_depth_tolerance must be >= 0");
  return true;
}

CameraRays::CameraRays(const CameraModel& camera) : camera_(camera), width_(camera.width) {
  ORG_CHECK(camera.width > 0 && camera.height > 0) << "camera size " << camera.width << "x" << camera.height;
  rays_.resize(static_cast<size_t>(camera.width) * camera.height);
  tbb::parallel_for(tbb::blocked_range<int>(0, camera.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < camera.width; ++x) {
        rays_[static_cast<size_t>(y) * width_ + x] = camera.Unproject(Eigen::Vector2d(x, y)).normalized();
      }
    }
  });
}

namespace {
// Gamma lookup over linear values in [0, 1] at 1/4096 steps.
struct GammaTable {
  float values[4097];
  GammaTable() {
    for (int i = 0; i <= 4096; ++i) values[i] = 255.0f * std::pow(i / 4096.0f, 1.0f / 2.2f);
  }
};
const GammaTable& Gamma() {
  static const GammaTable table;
  return table;
}
inline float GammaEncode(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f) * 4096.0f;
  const int i = static_cast<int>(c);
  if (i >= 4096) return Gamma().values[4096];
  const float f = c - static_cast<float>(i);
  return Gamma().values[i] * (1 - f) + Gamma().values[i + 1] * f;
}
}  // namespace

uint8_t ToByte(float linear) { return static_cast<uint8_t>(std::lround(GammaEncode(linear))); }

namespace {

// Box filter of the pixel (x, y), [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5], on
// an m x m grid of rays; *spread (optional) gets the largest difference
// between two samples (any channel).
Color PixelAverage(const Scene& scene, const CameraModel& camera, const Eigen::Matrix3d& r,
                   const Eigen::Vector3d& origin, const TraceOptions& trace, uint64_t key, int x, int y, int m,
                   float* spread) {
  Color sum(0, 0, 0), lo(1e9f, 1e9f, 1e9f), hi(-1e9f, -1e9f, -1e9f);
  for (int sy = 0; sy < m; ++sy) {
    for (int sx = 0; sx < m; ++sx) {
      const Eigen::Vector2d sub(x - 0.5 + (sx + 0.5) / m, y - 0.5 + (sy + 0.5) / m);
      const Ray ray{origin, r * camera.Unproject(sub).normalized()};
      const Color c = TraceRay(scene, ray, trace, HashMix(key, sx + 16 * m, sy)).color;
      sum += c;
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  }
  if (spread) *spread = (hi - lo).maxCoeff();
  return Color(sum / static_cast<float>(m * m));
}

// Colour of each mirrored pixel = base + w * (mean reflected colour of the
// mirrored pixels within `radius` whose reflected ray length differs by at
// most `tolerance` relative; rays that left the scene match each other).
void FilterGlossyReflections(const std::vector<MirrorTerm>& mirror, int w, int h, int radius, double tolerance,
                             std::vector<Color>* linear) {
  const float tol = static_cast<float>(tolerance);
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < w; ++x) {
        const MirrorTerm& c = mirror[static_cast<size_t>(y) * w + x];
        if (!c.mirrored) continue;
        // Depths compared in float, as they were stored before.
        const float c_depth = static_cast<float>(c.reflected_depth);
        const bool c_inf = std::isinf(c_depth);
        Color sum(0, 0, 0);
        int count = 0;
        for (int v = std::max(0, y - radius); v <= std::min(h - 1, y + radius); ++v) {
          for (int u = std::max(0, x - radius); u <= std::min(w - 1, x + radius); ++u) {
            const MirrorTerm& o = mirror[static_cast<size_t>(v) * w + u];
            if (!o.mirrored) continue;
            const float o_depth = static_cast<float>(o.reflected_depth);
            const bool similar = c_inf ? std::isinf(o_depth) : std::abs(o_depth - c_depth) <= tol * c_depth;
            if (!similar) continue;
            sum += o.reflected;
            ++count;
          }
        }
        (*linear)[static_cast<size_t>(y) * w + x] = c.base + sum * (c.weight / static_cast<float>(count));
      }
    }
  });
}

// Defocus, vignetting, shot noise and white balance (each only when on).
void ApplyCameraEffects(const RenderOptions& options, const CameraModel& camera, std::vector<Color>* linear) {
  const bool any = options.defocus_radius_px > 0 || options.vignetting > 0 || options.shot_noise > 0 ||
                   options.white_balance != Eigen::Vector3f::Ones();
  if (!any) return;
  cv::Mat image(camera.height, camera.width, CV_32FC3, linear->data());
  ApplyDefocus(options.defocus_radius_px, &image);
  ApplyVignetting(options.vignetting, Eigen::Vector2d(camera.cx, camera.cy), &image);
  // Photon noise of the exposed signal e x: e x + sqrt(k e x) N, i.e.
  // x + sqrt(k x / e) N before the exposure.
  AddShotNoise(options.shot_noise / options.exposure, HashMix(options.seed, 0x5407ULL), &image);
  ApplyWhiteBalance(options.white_balance, &image);
}

}  // namespace

RenderedView RenderView(const Scene& scene, const CameraModel& camera, const Rigid3& world_from_camera,
                        const RenderOptions& options, const CameraRays* rays) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  ORG_CHECK(camera.Validate().empty()) << camera.Validate();
  std::unique_ptr<CameraRays> own;
  if (rays == nullptr || rays->camera().width != camera.width || rays->camera().height != camera.height) {
    own = std::make_unique<CameraRays>(camera);
    rays = own.get();
  }
  RenderedView view;
  const int w = camera.width, h = camera.height;
  view.bgr.create(h, w, CV_8UC3);
  view.label.create(h, w, CV_8UC1);
  view.object_ids.create(h, w, CV_16UC1);
  view.depth.create(h, w, CV_32FC1);
  const Eigen::Matrix3d r = world_from_camera.RotationMatrix();
  const Eigen::Vector3d origin = world_from_camera.translation;
  const int n = options.samples_per_axis, m = options.edge_samples_per_axis;
  auto key_of = [&](int x, int y) { return HashMix(options.seed, static_cast<uint64_t>(x), static_cast<uint64_t>(y)); };
  // Pass 1: the centre ray (label, depth, colour) or the n x n average,
  // refined at once where its samples disagree.
  std::vector<Color> linear(static_cast<size_t>(w) * h);
  const bool filter_gloss = n == 1 && options.glossy_filter_radius > 0 && scene.gloss_roughness > 0 &&
                            options.trace.reflections && scene.reflection_strength > 0;
  std::vector<MirrorTerm> mirror(filter_gloss ? linear.size() : 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      auto* label = view.label.ptr<uint8_t>(y);
      auto* object = view.object_ids.ptr<uint16_t>(y);
      auto* depth = view.depth.ptr<float>(y);
      for (int x = 0; x < w; ++x) {
        const uint64_t key = key_of(x, y);
        const TraceResult res = TraceRay(scene, Ray{origin, r * rays->At(x, y)}, options.trace, key);
        label[x] = res.label;
        object[x] = res.object_id;
        depth[x] = static_cast<float>(res.depth);
        Color colour = res.color;
        if (filter_gloss) mirror[static_cast<size_t>(y) * w + x] = res.mirror;
        if (n > 1) {
          float spread = 0;
          colour = PixelAverage(scene, camera, r, origin, options.trace, key, x, y, n, &spread);
          if (m > n && spread > options.edge_threshold) {
            colour = PixelAverage(scene, camera, r, origin, options.trace, key, x, y, m, nullptr);
          }
        }
        linear[static_cast<size_t>(y) * w + x] = colour;
      }
    }
  });
  if (filter_gloss) {
    FilterGlossyReflections(mirror, w, h, options.glossy_filter_radius, options.glossy_filter_depth_tolerance,
                            &linear);
  }
  // Pass 2 (one ray per pixel): pixels that differ from a 4-neighbour by
  // more than the threshold are averaged over m x m rays.
  if (n == 1 && m > 1) {
    std::vector<Color> refined = linear;
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y < rows.end(); ++y) {
        for (int x = 0; x < w; ++x) {
          const Color& c = linear[static_cast<size_t>(y) * w + x];
          bool edge = false;
          for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
            const int u = x + dx, v = y + dy;
            if (u < 0 || v < 0 || u >= w || v >= h) continue;
            edge = edge || (linear[static_cast<size_t>(v) * w + u] - c).cwiseAbs().maxCoeff() > options.edge_threshold;
          }
          if (edge) {
            refined[static_cast<size_t>(y) * w + x] =
                PixelAverage(scene, camera, r, origin, options.trace, key_of(x, y), x, y, m, nullptr);
          }
        }
      }
    });
    linear.swap(refined);
  }
  if (options.blur_sigma_px > 0) {
    static_assert(sizeof(Color) == 3 * sizeof(float), "Color must be 3 packed floats");
    cv::Mat image(h, w, CV_32FC3, linear.data());
    cv::GaussianBlur(image.clone(), image, cv::Size(0, 0), options.blur_sigma_px, options.blur_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  ApplyCameraEffects(options, camera, &linear);
  // Exposure, gamma, sensor noise.
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      auto* bgr = view.bgr.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        const uint64_t key = key_of(x, y);
        const Color colour = linear[static_cast<size_t>(y) * w + x] * static_cast<float>(options.exposure);
        // One hash per pixel, two more splitmix rounds for the other channels.
        uint64_t bits = HashMix(key, 77);
        for (int c = 0; c < 3; ++c) {
          float v = GammaEncode(colour[c]);
          if (options.noise_sigma > 0) {
            v += static_cast<float>(options.noise_sigma * NormalFromBits(bits));
            bits = HashNext(bits);
          }
          // RGB -> BGR; round half up (v >= 0 after the clamp).
          bgr[x][2 - c] = static_cast<uint8_t>(std::clamp(v, 0.0f, 255.0f) + 0.5f);
        }
      }
    }
  });
  return view;
}

}  // namespace org::sim
