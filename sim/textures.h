#pragma once

// Procedural surface textures of the renderer: floors, walls, wall
// decorations (posters, doors, TV panels), furniture and obstacle finishes.
//
// A texture is a pure function of a surface coordinate (u, v) in metres and
// the face's extent (su, sv), plus the material's parameters and seed, so
// the same point always has the same colour in every frame and from every
// thread. Colours are linear RGB in [0, 1].
//
// Floor families (what `--floor-families` picks from):
//   tiles   square tiles of edge `scale` with grout lines of width `param`
//           (metres), per-tile shade variation and fine noise;
//   marble  fractal noise with veins |sin(u/scale + 6 fbm)|^(1/4) darkened;
//   wood    planks of width `scale` along u with staggered joints and a grain
//           of stretched noise;
//   plain   an almost uniform finish with terrazzo-like speckles.
// The detector tracks edge points with optical flow, so every family has
// real contrast at several scales (joints, grain, speckles).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace org::sim {

using Color = Eigen::Vector3f;

enum class TextureKind {
  kPlain,      // base colour with faint noise (furniture, obstacles)
  kTiles,      // floor family
  kMarble,     // floor family
  kWood,       // floor family (also doors, benches)
  kTerrazzo,   // floor family "plain"
  kPlaster,    // wall paint with soft blotches
  kPanels,     // wall cladding: vertical panels of width `scale`
  kPoster,     // framed picture with random blocks, discs and text lines
  kDoor,       // door leaf with a frame, a handle and a glass strip
  kTvPanel,    // black bezel around a bright screen image
  kStripes,    // stripes along v of period `scale` (fabric, clothes, boxes)
  kFoliage,    // leafy green noise (plants)
  kScreen,     // phone: dark glass with a thin light rim
  kBoard,      // calibration board: colour from Scene::boards[board]
};

enum class FloorFamily { kTiles, kMarble, kWood, kPlain };
std::string FloorFamilyToString(FloorFamily family);
// Throws org::UsageError listing the names on an unknown one.
FloorFamily FloorFamilyFromString(const std::string& name);
std::vector<FloorFamily> AllFloorFamilies();

struct Material {
  TextureKind kind = TextureKind::kPlain;
  Color base{0.6f, 0.6f, 0.6f};
  Color accent{0.3f, 0.3f, 0.3f};  // grout, veins, frame, second stripe colour
  Color detail{0.9f, 0.9f, 0.9f};  // third colour (poster blocks, handle)
  double scale = 0.5;               // feature size (m)
  double param = 0.005;             // kind specific (grout width m, vein strength)
  uint64_t seed = 0;
  float emission = 0.0f;            // > 0: self-lit (light panel), colour base * emission
  int board = -1;                   // kBoard: index into Scene::boards
};

// Surface coordinate of a hit: (u, v) in metres from the face's corner and
// the face's extent (su, sv) in metres (0 when unbounded, e.g. the floor).
struct TexCoord {
  double u = 0, v = 0;
  double su = 0, sv = 0;
  int face = 0;
};

// Colour of a non-board material at a surface point (kBoard is resolved by
// the scene, which owns the board patterns).
Color EvaluateTexture(const Material& material, const TexCoord& tc);

}  // namespace org::sim
