#include "sim/textures.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "sim/sampling.h"

namespace org::sim {

std::string FloorFamilyToString(FloorFamily family) {
  switch (family) {
    case FloorFamily::kTiles: return "tiles";
    case FloorFamily::kMarble: return "marble";
    case FloorFamily::kWood: return "wood";
    case FloorFamily::kPlain: return "plain";
  }
  return "?";
}

FloorFamily FloorFamilyFromString(const std::string& name) {
  for (FloorFamily f : AllFloorFamilies()) {
    if (FloorFamilyToString(f) == name) return f;
  }
  throw UsageError("unknown floor family '" + name + "' (expected tiles, marble, wood or plain)");
}

std::vector<FloorFamily> AllFloorFamilies() {
  return {FloorFamily::kTiles, FloorFamily::kMarble, FloorFamily::kWood, FloorFamily::kPlain};
}

namespace {

inline Color Mix(const Color& a, const Color& b, double t) {
  const float f = static_cast<float>(std::clamp(t, 0.0, 1.0));
  return a * (1.0f - f) + b * f;
}

inline double Fract(double x) { return x - std::floor(x); }

Color Tiles(const Material& m, const TexCoord& tc) {
  const double su = tc.u / m.scale, sv = tc.v / m.scale;
  const double iu = std::floor(su), iv = std::floor(sv);
  const double du = (su - iu) * m.scale, dv = (sv - iv) * m.scale;
  const double half = 0.5 * m.param;
  const double edge = std::min({du, m.scale - du, dv, m.scale - dv});
  // Per-tile shade and a faint cloudy pattern inside each tile.
  const double shade = 0.85 + 0.3 * HashUniform(static_cast<uint64_t>(iu), static_cast<uint64_t>(iv), m.seed);
  const double cloud = Fbm(tc.u * 6.0, tc.v * 6.0, m.seed + 7, 3);
  Color c = m.base * static_cast<float>(shade * (0.85 + 0.3 * cloud));
  if (edge < half) return m.accent * static_cast<float>(0.9 + 0.2 * cloud);
  // Bevel: slightly darker just inside the joint.
  if (edge < 2.0 * half) c *= 0.9f;
  return c;
}

Color Marble(const Material& m, const TexCoord& tc) {
  const double n = Fbm(tc.u / m.scale, tc.v / m.scale, m.seed, 5);
  const double veins = std::pow(std::abs(std::sin((tc.u + 0.6 * tc.v) / m.scale * 3.0 + 9.0 * n)), 0.25);
  const double fine = Fbm(tc.u * 20.0, tc.v * 20.0, m.seed + 3, 2);
  Color c = Mix(m.accent, m.base, veins);
  return c * static_cast<float>(0.85 + 0.3 * fine);
}

Color Wood(const Material& m, const TexCoord& tc) {
  // Planks run along u; row r has joints every `plank_length`, staggered.
  const double row = std::floor(tc.v / m.scale);
  const double plank_length = m.scale * 8.0;
  const double offset = HashUniform(static_cast<uint64_t>(row), 11, m.seed) * plank_length;
  const double along = (tc.u + offset) / plank_length;
  const double plank = std::floor(along);
  const double dv = tc.v - row * m.scale;
  const double du = (along - plank) * plank_length;
  const double joint = std::min({dv, m.scale - dv, du, plank_length - du});
  const uint64_t id = HashMix(static_cast<uint64_t>(row), static_cast<uint64_t>(plank), m.seed);
  const double tone = 0.75 + 0.4 * HashUniform(id);
  const double grain = Fbm(tc.u * 3.0, tc.v * 60.0 + static_cast<double>(id % 97), m.seed + 5, 4);
  const double rings = 0.5 + 0.5 * std::sin(tc.v * 180.0 + 14.0 * grain);
  Color c = Mix(m.base, m.accent, 0.25 + 0.5 * rings * grain) * static_cast<float>(tone);
  if (joint < m.param) c *= 0.45f;
  return c;
}

Color Terrazzo(const Material& m, const TexCoord& tc) {
  const double cloud = Fbm(tc.u / m.scale, tc.v / m.scale, m.seed, 3);
  Color c = m.base * static_cast<float>(0.9 + 0.2 * cloud);
  // Speckles: one chip per 2 cm cell with probability 0.35.
  const double cell = 0.02;
  const double cu = std::floor(tc.u / cell), cv = std::floor(tc.v / cell);
  const uint64_t h = HashMix(static_cast<uint64_t>(cu), static_cast<uint64_t>(cv), m.seed + 1);
  if ((h & 0xff) < 90) {
    const double px = (cu + 0.2 + 0.6 * HashUniform(h, 1)) * cell;
    const double py = (cv + 0.2 + 0.6 * HashUniform(h, 2)) * cell;
    const double r = cell * (0.12 + 0.25 * HashUniform(h, 3));
    if ((tc.u - px) * (tc.u - px) + (tc.v - py) * (tc.v - py) < r * r) {
      return HashUniform(h, 4) < 0.5 ? m.accent : m.detail;
    }
  }
  return c;
}

Color Plaster(const Material& m, const TexCoord& tc) {
  const double blot = Fbm(tc.u / m.scale, tc.v / m.scale, m.seed, 4);
  const double fine = ValueNoise(tc.u * 80.0, tc.v * 80.0, m.seed + 9);
  return m.base * static_cast<float>(0.8 + 0.35 * blot + 0.06 * fine);
}

Color Panels(const Material& m, const TexCoord& tc) {
  const double p = tc.u / m.scale;
  const double d = (p - std::floor(p)) * m.scale;
  const double tone = 0.85 + 0.25 * HashUniform(static_cast<uint64_t>(std::floor(p)), m.seed);
  Color c = m.base * static_cast<float>(tone * (0.9 + 0.15 * Fbm(tc.u * 4.0, tc.v * 4.0, m.seed, 2)));
  if (d < 0.012 || m.scale - d < 0.012) return m.accent;
  return c;
}

// Random blocks, discs and "text" lines inside a frame; all from the seed.
Color Poster(const Material& m, const TexCoord& tc) {
  const double s = tc.su > 0 ? tc.u / tc.su : Fract(tc.u);
  const double t = tc.sv > 0 ? tc.v / tc.sv : Fract(tc.v);
  const double frame = 0.04;
  if (s < frame || s > 1 - frame || t < frame || t > 1 - frame) return m.accent;
  Color c = Mix(m.base, m.detail, t * 0.5);
  for (int k = 0; k < 5; ++k) {
    const double x0 = HashUniform(m.seed, k, 1) * 0.7 + 0.05, y0 = HashUniform(m.seed, k, 2) * 0.6 + 0.3;
    const double w = 0.1 + 0.3 * HashUniform(m.seed, k, 3), h = 0.08 + 0.25 * HashUniform(m.seed, k, 4);
    const Color block(static_cast<float>(HashUniform(m.seed, k, 5)), static_cast<float>(HashUniform(m.seed, k, 6)),
                      static_cast<float>(HashUniform(m.seed, k, 7)));
    if (HashUniform(m.seed, k, 8) < 0.5) {
      const double dx = (s - x0 - w / 2) / (w / 2), dy = (t - y0 - h / 2) / (w / 2);
      if (dx * dx + dy * dy < 1.0) c = block;
    } else if (s > x0 && s < x0 + w && t > y0 && t < y0 + h) {
      c = block;
    }
  }
  // Text lines near the bottom.
  if (t > 0.08 && t < 0.28) {
    const double line = (t - 0.08) / 0.05;
    const double in_line = line - std::floor(line);
    const double word = std::floor(s * 14.0);
    if (in_line < 0.5 && HashUniform(m.seed, static_cast<uint64_t>(word), static_cast<uint64_t>(line)) < 0.7 &&
        s > 0.1 && s < 0.9) {
      c = m.accent * 0.6f;
    }
  }
  return c;
}

Color Door(const Material& m, const TexCoord& tc) {
  const double s = tc.su > 0 ? tc.u / tc.su : Fract(tc.u);
  const double t = tc.sv > 0 ? tc.v / tc.sv : Fract(tc.v);
  const double fw = 0.05;  // frame, as a fraction of the width
  if (s < fw || s > 1 - fw || t > 1 - fw * 0.5) return m.accent;
  // Handle at 45% of the height, near one side.
  if (s > 0.8 && s < 0.9 && t > 0.44 && t < 0.47) return m.detail;
  // Glass strip in the upper part.
  if (s > 0.35 && s < 0.65 && t > 0.6 && t < 0.88) return m.detail * 0.35f + Color(0.1f, 0.12f, 0.15f);
  const double grain = Fbm(tc.u * 4.0, tc.v * 40.0, m.seed, 3);
  return m.base * static_cast<float>(0.85 + 0.3 * grain);
}

Color TvPanel(const Material& m, const TexCoord& tc) {
  const double s = tc.su > 0 ? tc.u / tc.su : Fract(tc.u);
  const double t = tc.sv > 0 ? tc.v / tc.sv : Fract(tc.v);
  if (s < 0.04 || s > 0.96 || t < 0.06 || t > 0.94) return Color(0.03f, 0.03f, 0.035f);
  // Screen: a gradient with a few bright blocks (a slide or a timetable).
  Color c = Mix(m.base, m.detail, t);
  for (int k = 0; k < 4; ++k) {
    const double y0 = 0.15 + 0.18 * k;
    if (t > y0 && t < y0 + 0.1 && s > 0.1 && s < 0.1 + 0.8 * HashUniform(m.seed, k)) c = m.accent;
  }
  return c;
}

Color Stripes(const Material& m, const TexCoord& tc) {
  const double p = Fract(tc.v / m.scale);
  return p < 0.5 ? m.base : m.accent;
}

Color Foliage(const Material& m, const TexCoord& tc) {
  const double n = Fbm(tc.u * 18.0, tc.v * 18.0, m.seed, 4);
  return Mix(m.accent, m.base, n * 1.6 - 0.3);
}

Color Screen(const Material& m, const TexCoord& tc) {
  const double s = tc.su > 0 ? tc.u / tc.su : 0.5;
  const double t = tc.sv > 0 ? tc.v / tc.sv : 0.5;
  if (s < 0.06 || s > 0.94 || t < 0.04 || t > 0.96) return m.accent;
  return m.base;
}

}  // namespace

Color EvaluateTexture(const Material& m, const TexCoord& tc) {
  switch (m.kind) {
    case TextureKind::kPlain:
      return m.base * static_cast<float>(0.92 + 0.16 * ValueNoise(tc.u * 30.0, tc.v * 30.0, m.seed));
    case TextureKind::kTiles: return Tiles(m, tc);
    case TextureKind::kMarble: return Marble(m, tc);
    case TextureKind::kWood: return Wood(m, tc);
    case TextureKind::kTerrazzo: return Terrazzo(m, tc);
    case TextureKind::kPlaster: return Plaster(m, tc);
    case TextureKind::kPanels: return Panels(m, tc);
    case TextureKind::kPoster: return Poster(m, tc);
    case TextureKind::kDoor: return Door(m, tc);
    case TextureKind::kTvPanel: return TvPanel(m, tc);
    case TextureKind::kStripes: return Stripes(m, tc);
    case TextureKind::kFoliage: return Foliage(m, tc);
    case TextureKind::kScreen: return Screen(m, tc);
    case TextureKind::kBoard: return m.base;  // resolved by the scene
  }
  return m.base;
}

}  // namespace org::sim
