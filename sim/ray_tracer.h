#pragma once

// Shading of one ray in a Scene (Whitted style, one bounce off the floor).
//
// Primary ray: nearest of the floor plane (t = -o_z / d_z for d_z < 0) and
// the shapes (BVH). A surface point's colour is
//   albedo * (ambient + sum_l V_l E_l),  E_l = I_l max(0, n . l) / (1 + r^2 / range^2),
// V_l the shadow ray's visibility (shapes only; the floor casts none; no
// shadow ray for a light whose E_l is under 1e-3 of white).
// Emissive materials (light panels) return base * emission unlit.
// A floor hit adds the mirror reflection (Scene's header gives the weight),
// traced one level deep, the reflected surface shaded without shadow rays
// (reflection_shadows turns them on) and never reflecting again. On a glossy
// floor (Scene::gloss_roughness > 0) the mirror ray is jittered by
// N(0, roughness) per axis, keyed on the 2 mm floor cell (no flicker);
// TraceResult keeps the mirror term apart so RenderView can average it
// over neighbouring pixels.
// Shadow rays starting at or below a light use Scene::shadow_bvh (the
// shapes that reach below the light), others the full BVH.
//
// The label is decided by the primary ray alone: 1 on the floor (whatever is
// reflected in it), the shape's label on a shape, 0 when nothing is hit; so
// is the object id (Scene::ObjectIdOf; 1 the floor, 0 nothing).

#include <cstdint>

#include "sim/scene.h"

namespace org::sim {

struct TraceOptions {
  bool shadows = true;               // shadow rays from primary hits
  bool reflections = true;           // the floor's mirror term
  bool reflection_shadows = false;   // shadow rays from reflected hits too
  int glossy_samples = 1;            // jittered reflected rays per floor hit when gloss_roughness > 0
                                     // (RenderView averages the reflection over neighbouring floor
                                     // pixels, so one ray per pixel looks smooth there)
};

// The mirror term of a floor hit: color = base + weight * reflected.
struct MirrorTerm {
  bool mirrored = false;      // a floor hit with a reflection (else the rest is unset)
  Color base{0, 0, 0};        // (1 - w) * shaded floor
  Color reflected{0, 0, 0};   // mean colour of the reflected rays
  float weight = 0;           // w
  double reflected_depth = 0; // length of the first reflected ray (inf when it left the scene)
};

struct TraceResult {
  Color color{0, 0, 0};  // linear RGB
  uint8_t label = 0;
  uint16_t object_id = 0;  // Scene's object id of the primary hit (0 nothing, 1 floor)
  double depth = 0;      // t of the primary hit (inf when nothing)
  MirrorTerm mirror;
};

// `pixel_key`: a hash of frame and pixel, for per-pixel randomness (the
// glossy jitter itself is keyed on the floor point, so it does not flicker).
TraceResult TraceRay(const Scene& scene, const Ray& ray, const TraceOptions& options, uint64_t pixel_key);

}  // namespace org::sim
