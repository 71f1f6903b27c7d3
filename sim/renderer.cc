#include "sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "sim/sampling.h"

namespace org::sim {

bool RenderOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (samples_per_axis < 1 || samples_per_axis > 8) return fail("samples_per_axis must be in 1..8");
  if (!(exposure > 0)) return fail("exposure must be > 0");
  if (!(noise_sigma >= 0)) return fail("noise_sigma must be >= 0");
  if (trace.glossy_samples < 1) return fail("glossy_samples must be >= 1");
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
  view.bgr.create(camera.height, camera.width, CV_8UC3);
  view.label.create(camera.height, camera.width, CV_8UC1);
  view.depth.create(camera.height, camera.width, CV_32FC1);
  const Eigen::Matrix3d r = world_from_camera.RotationMatrix();
  const Eigen::Vector3d origin = world_from_camera.translation;
  const int n = options.samples_per_axis;
  tbb::parallel_for(tbb::blocked_range<int>(0, camera.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      auto* bgr = view.bgr.ptr<cv::Vec3b>(y);
      auto* label = view.label.ptr<uint8_t>(y);
      auto* depth = view.depth.ptr<float>(y);
      for (int x = 0; x < camera.width; ++x) {
        const uint64_t key = HashMix(options.seed, static_cast<uint64_t>(x), static_cast<uint64_t>(y));
        const Ray centre{origin, r * rays->At(x, y)};
        TraceResult res = TraceRay(scene, centre, options.trace, key);
        label[x] = res.label;
        depth[x] = static_cast<float>(res.depth);
        Color colour = res.color;
        if (n > 1) {
          colour.setZero();
          for (int sy = 0; sy < n; ++sy) {
            for (int sx = 0; sx < n; ++sx) {
              const Eigen::Vector2d sub(x - 0.5 + (sx + 0.5) / n, y - 0.5 + (sy + 0.5) / n);
              const Ray ray{origin, r * camera.Unproject(sub).normalized()};
              colour += TraceRay(scene, ray, options.trace, HashMix(key, sx, sy)).color;
            }
          }
          colour /= static_cast<float>(n * n);
        }
        colour *= static_cast<float>(options.exposure);
        for (int c = 0; c < 3; ++c) {
          float v = GammaEncode(colour[c]);
          if (options.noise_sigma > 0) {
            v += static_cast<float>(options.noise_sigma * HashNormal(key, 77, static_cast<uint64_t>(c)));
          }
          // RGB -> BGR.
          bgr[x][2 - c] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
        }
      }
    }
  });
  return view;
}

}  // namespace org::sim
