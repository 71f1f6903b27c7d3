#include "sim/ray_tracer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "capture/dataset/sequence.h"
#include "sim/sampling.h"

namespace org::sim {

namespace {

constexpr double kEps = 1e-6;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct SurfaceHit {
  double t = kInf;
  int shape = -2;  // -1 floor, >= 0 shape index, -2 nothing
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
  Eigen::Vector3d local_point;
  TexCoord tex;
};

SurfaceHit Nearest(const Scene& scene, const Ray& ray, bool with_floor) {
  SurfaceHit best;
  if (with_floor && scene.has_floor && ray.direction.z() < -1e-12 && ray.origin.z() > 0) {
    const double t = -ray.origin.z() / ray.direction.z();
    best.t = t;
    best.shape = -1;
  }
  if (auto hit = scene.bvh.Closest(scene.shapes, ray, kEps, best.t)) {
    best.t = hit->hit.t;
    best.shape = hit->shape;
    best.normal = hit->hit.normal;
    best.local_point = hit->hit.local_point;
    best.tex = hit->hit.tex;
  }
  if (best.shape == -2) return best;
  best.point = ray.origin + best.t * ray.direction;
  if (best.shape == -1) {
    best.point.z() = 0.0;
    best.normal = Eigen::Vector3d::UnitZ();
    best.local_point = best.point;
    best.tex = TexCoord{best.point.x(), best.point.y(), 0, 0, 0};
  }
  return best;
}

const Material& MaterialOf(const Scene& scene, const SurfaceHit& hit) {
  return hit.shape == -1 ? scene.floor : scene.materials[scene.shapes[hit.shape].material];
}

const Decal* DecalAt(const Scene& scene, const SurfaceHit& hit) {
  for (const Decal& decal : scene.decals) {
    if (decal.shape != hit.shape) continue;
    if ((hit.local_point - decal.centre).squaredNorm() < decal.radius * decal.radius) return &decal;
  }
  return nullptr;
}

Color Albedo(const Scene& scene, const SurfaceHit& hit) {
  const Material& m = MaterialOf(scene, hit);
  if (m.kind == TextureKind::kBoard && m.board >= 0 && m.board < static_cast<int>(scene.patterns.size())) {
    return scene.patterns[m.board]->At(hit.tex);
  }
  return EvaluateTexture(m, hit.tex);
}

Color Lighting(const Scene& scene, const SurfaceHit& hit, bool shadows) {
  Color light = scene.ambient;
  const size_t built = std::min(scene.shadow_bvh.size(), scene.shadow_bvh_z.size());
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const PointLight& l = scene.lights[i];
    const Eigen::Vector3d to_light = l.position - hit.point;
    const double dist = to_light.norm();
    const Eigen::Vector3d dir = to_light / dist;
    const double cos = hit.normal.dot(dir);
    if (cos <= 0) continue;
    const double e = cos / (1.0 + dist * dist / (l.range * l.range));
    // A light adding under 1/1000 of full white is not worth a shadow ray.
    if (e * l.intensity.maxCoeff() < 1e-3) {
      light += l.intensity * static_cast<float>(e);
      continue;
    }
    if (shadows) {
      const Ray shadow{hit.point + 1e-5 * hit.normal, dir};
      const Bvh& occluders =
          i < built && scene.shadow_bvh_z[i] == l.position.z() && shadow.origin.z() <= l.position.z()
              ? scene.shadow_bvh[i]
              : scene.bvh;
      if (occluders.Any(scene.shapes, shadow, kEps, dist - 1e-4)) continue;
    }
    light += l.intensity * static_cast<float>(e);
  }
  return light;
}

Color ShadeSurface(const Scene& scene, const SurfaceHit& hit, bool shadows, const Decal* decal) {
  const Material& m = MaterialOf(scene, hit);
  if (m.emission > 0) return m.base * m.emission;
  if (decal) return decal->color;
  return Albedo(scene, hit).cwiseProduct(Lighting(scene, hit, shadows));
}

double ReflectionWeight(double strength, double cos_incidence) {
  const double g = 1.0 - std::clamp(cos_incidence, 0.0, 1.0);
  const double g2 = g * g;
  const double f = g2 * g2 * g;
  return std::min(0.92, strength * (1.0 + f));
}

}  // namespace

TraceResult TraceRay(const Scene& scene, const Ray& ray, const TraceOptions& options, uint64_t pixel_key) {
  TraceResult result;
  const SurfaceHit hit = Nearest(scene, ray, true);
  if (hit.shape == -2) {
    result.color = scene.background;
    result.depth = kInf;
    return result;
  }
  result.depth = hit.t;
  result.label = hit.shape == -1 ? kLabelFloor : static_cast<uint8_t>(scene.shapes[hit.shape].label);
  result.object_id = hit.shape == -1 ? uint16_t{1} : scene.ObjectIdOf(hit.shape);
  const Decal* decal = DecalAt(scene, hit);
  Color surface = ShadeSurface(scene, hit, options.shadows, decal);
  // Decals are flat matte paint: their colour as is, no mirror term.
  if (hit.shape != -1 || decal != nullptr || !options.reflections || scene.reflection_strength <= 0) {
    result.color = surface;
    return result;
  }
  // Mirror bounce off the floor (normal +z): reflect the direction's z.
  const double w = ReflectionWeight(scene.reflection_strength, -ray.direction.z());
  const int samples = scene.gloss_roughness > 0 ? options.glossy_samples : 1;
  // The jitter is fixed to the floor point (2 mm cells), not to the pixel or
  // frame: the glossy pattern stays on the floor as the camera moves instead
  // of flickering (which optical flow would see as motion).
  const uint64_t gloss_key = HashMix(static_cast<uint64_t>(static_cast<int64_t>(std::floor(hit.point.x() * 500.0))),
                                     static_cast<uint64_t>(static_cast<int64_t>(std::floor(hit.point.y() * 500.0))),
                                     0x9105ULL);
  (void)pixel_key;
  Color reflected(0, 0, 0);
  double reflected_depth = kInf;
  for (int s = 0; s < samples; ++s) {
    Eigen::Vector3d d(ray.direction.x(), ray.direction.y(), -ray.direction.z());
    if (scene.gloss_roughness > 0) {
      d.x() += scene.gloss_roughness * HashNormal(gloss_key, static_cast<uint64_t>(s), 1);
      d.y() += scene.gloss_roughness * HashNormal(gloss_key, static_cast<uint64_t>(s), 2);
      d.z() = std::max(d.z(), 1e-3);
      d.normalize();
    }
    const Ray bounce{hit.point + Eigen::Vector3d(0, 0, 1e-6), d};
    const SurfaceHit second = Nearest(scene, bounce, false);
    if (s == 0) reflected_depth = second.t;
    reflected += second.shape == -2 ? scene.background
                                    : ShadeSurface(scene, second, options.reflection_shadows, DecalAt(scene, second));
  }
  reflected /= static_cast<float>(samples);
  MirrorTerm& m = result.mirror;
  m.mirrored = true;
  m.base = surface * static_cast<float>(1.0 - w);
  m.reflected = reflected;
  m.weight = static_cast<float>(w);
  m.reflected_depth = reflected_depth;
  result.color = m.base + reflected * m.weight;
  return result;
}

}  // namespace org::sim
