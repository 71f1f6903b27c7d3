#pragma once

// What the renderer draws: a glossy floor (the world's z = 0 plane, which is
// the odometry frame's floor), shapes standing on it or fixed to walls and
// ceiling, point lights, and decals (small discs of flat colour used as
// geometric markers by the tests and recordings).
//
// World frame = odometry frame of formats.md s.1: z up, the floor at z = 0.
// Labels: the floor is label 1 (kLabelFloor); shapes carry 0 (background:
// walls, furniture) or their obstacle instance id (>= 2).
// Object ids (capture/dataset/object_ids.h): 0 nothing, 1 the floor, and
// per shape 2 + its index, except that all shapes of one obstacle instance
// (same label >= 2: a bottle and its cap, a cable's links, a stool's legs)
// share the id of its first shape. Shapes keep their indices while a
// sequence is rendered, so the ids are the same in every frame.
//
// Floor appearance: colour = (1 - w) * albedo * lighting + w * reflection,
// with the Schlick-like weight
//   w = min(0.92, s * (1 + (1 - cos th)^5)),   cos th = -d_z,
// s = reflection_strength (0.1..0.7 per scene), th the incidence angle. With
// gloss_roughness > 0 the reflected ray is jittered (a glossy, blurred mirror).

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/error.h"
#include "sim/bvh.h"
#include "sim/shapes.h"
#include "sim/textures.h"

namespace org::sim {

struct PointLight {
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 3);
  // Irradiance scale: E = intensity * cos / (1 + dist^2 / range^2).
  Color intensity{1.0f, 1.0f, 1.0f};
  double range = 5.0;  // m
};

// A disc of flat, unlit colour (matte paint: no lighting, no mirror term)
// on a surface: on the floor (shape = -1, centre in
// world coordinates, disc in the z = 0 plane) or on a shape (centre in that
// shape's local frame; painted where |local hit - centre| < radius).
struct Decal {
  int shape = -1;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.01;
  Color color{1.0f, 0.0f, 1.0f};
};

// A texture owned by the scene (calibration boards): colour at a face's
// surface coordinate.
class SurfacePattern {
 public:
  virtual ~SurfacePattern() = default;
  virtual Color At(const TexCoord& tc) const = 0;
};

// What the generator placed, for ground truth and summaries.
struct ObstacleInfo {
  int label = 0;               // instance id (>= 2)
  std::string type;            // "box", "phone", "bottle", ...
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // world (m)
  double size = 0.0;           // largest extent (m)
};

struct Scene {
  std::string name;  // e.g. "03_Corridor_Tiles"
  std::vector<Shape> shapes;
  std::vector<Material> materials;
  std::vector<PointLight> lights;
  std::vector<Decal> decals;
  std::vector<std::shared_ptr<const SurfacePattern>> patterns;
  std::vector<ObstacleInfo> obstacles;

  bool has_floor = true;
  Material floor;
  FloorFamily floor_family = FloorFamily::kTiles;
  double reflection_strength = 0.4;  // s in [0, 1)
  double gloss_roughness = 0.0;      // std of the reflected direction's jitter (rad)
  Color ambient{0.25f, 0.25f, 0.25f};
  Color background{0.1f, 0.1f, 0.1f};  // rays that leave the scene

  Bvh bvh;
  // Per light, the shapes that can shadow a point below it: a shadow ray
  // from z <= light z to the light stays at or below that height, so shapes
  // entirely above it (ceiling, light panels) are left out. Used for shadow
  // rays that start at or below the light; empty until Build().
  // shadow_bvh_z[l]: the light height it was built for (a light moved or
  // added since falls back to `bvh`).
  std::vector<Bvh> shadow_bvh;
  std::vector<double> shadow_bvh_z;
  // Object id of each shape (see above); empty until Build().
  std::vector<uint16_t> object_ids;

  // Object id of shape `index` (2 + index before Build()).
  uint16_t ObjectIdOf(int index) const {
    return static_cast<size_t>(index) < object_ids.size() ? object_ids[static_cast<size_t>(index)]
                                                          : static_cast<uint16_t>(2 + index);
  }

  int AddMaterial(const Material& m) {
    materials.push_back(m);
    return static_cast<int>(materials.size()) - 1;
  }
  int AddShape(const Shape& s) {
    shapes.push_back(s);
    return static_cast<int>(shapes.size()) - 1;
  }
  // Builds the BVHs; call after the last AddShape / light and before rendering.
  void Build() {
    BuildObjectIds();
    bvh.Build(shapes);
    shadow_bvh.assign(lights.size(), Bvh());
    shadow_bvh_z.assign(lights.size(), 0.0);
    for (size_t l = 0; l < lights.size(); ++l) {
      shadow_bvh_z[l] = lights[l].position.z();
      std::vector<int> below;
      for (size_t i = 0; i < shapes.size(); ++i) {
        if (shapes[i].Bounds().min.z() <= lights[l].position.z()) below.push_back(static_cast<int>(i));
      }
      shadow_bvh[l].Build(shapes, below);
    }
  }

 private:
  void BuildObjectIds() {
    // 16-bit ids: 2 + index must fit.
    ORG_CHECK(shapes.size() <= 65533) << "too many shapes for 16-bit object ids: " << shapes.size();
    object_ids.assign(shapes.size(), 0);
    std::map<int, uint16_t> first_of_label;
    for (size_t i = 0; i < shapes.size(); ++i) {
      const uint16_t own = static_cast<uint16_t>(2 + i);
      object_ids[i] = shapes[i].label >= 2 ? first_of_label.try_emplace(shapes[i].label, own).first->second : own;
    }
  }
};

}  // namespace org::sim
