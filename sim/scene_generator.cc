#include "sim/scene_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace org::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

Color Hsv(double h, double s, double v) {
  h = std::fmod(std::fmod(h, 1.0) + 1.0, 1.0) * 6.0;
  const int i = static_cast<int>(h);
  const double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (i) {
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    case 5: r = v, g = p, b = q; break;
    default: break;
  }
  return Color(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b));
}

Color RandomColor(SimRng& rng, double s_lo = 0.3, double s_hi = 0.9, double v_lo = 0.25, double v_hi = 0.9) {
  return Hsv(rng.Uniform(), rng.Uniform(s_lo, s_hi), rng.Uniform(v_lo, v_hi));
}

Color Pastel(SimRng& rng) { return Hsv(rng.Uniform(), rng.Uniform(0.05, 0.3), rng.Uniform(0.6, 0.92)); }

template <typename T>
std::string JoinNames(const std::vector<T>& all, std::string (*name)(T)) {
  std::string s;
  for (const T& v : all) s += (s.empty() ? "" : ", ") + name(v);
  return s;
}

std::string Capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// A wall's inner face: from a to b (counter-clockwise seen from above), the
// room on its left.
struct Wall {
  Eigen::Vector2d a, b;
  Eigen::Vector2d Tangent() const { return (b - a).normalized(); }
  Eigen::Vector2d Inward() const {
    const Eigen::Vector2d t = Tangent();
    return Eigen::Vector2d(-t.y(), t.x());
  }
  double Length() const { return (b - a).norm(); }
};

// A flat box on a wall: local x along the wall, y out of it, z up.
void AddOnWall(Scene* scene, const Wall& wall, double s, double z_bottom, double width, double height, double depth,
               int material, int label = 0) {
  const Eigen::Vector2d t = wall.Tangent(), n = wall.Inward();
  const Eigen::Vector2d c = wall.a + s * t + 0.5 * depth * n;
  // Local y must point out of the wall (into the room): yaw of local x = t.
  const double yaw = std::atan2(t.y(), t.x());
  Rigid3 pose = PlanarPose(c.x(), c.y(), yaw);
  pose.translation.z() = z_bottom + 0.5 * height;
  scene->AddShape(MakeBox(pose, Eigen::Vector3d(0.5 * width, 0.5 * depth, 0.5 * height), material, label));
}

struct Footprint {
  double x0, y0, x1, y1;
  bool Overlaps(const Footprint& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

struct RoomBuilder {
  Scene* scene;
  SimRng& rng;
  double x0, y0, x1, y1, height;
  DriveArea keep_free;               // furniture stays out of this (drive area plus a margin)
  std::vector<Footprint> taken;      // footprints of furniture placed so far
  std::vector<Wall> walls;

  RoomBuilder(Scene* s, SimRng& r, double ax0, double ay0, double ax1, double ay1, double h)
      : scene(s), rng(r), x0(ax0), y0(ay0), x1(ax1), y1(ay1), height(h) {
    walls = {Wall{{x0, y0}, {x1, y0}}, Wall{{x1, y0}, {x1, y1}}, Wall{{x1, y1}, {x0, y1}}, Wall{{x0, y1}, {x0, y0}}};
  }

  int Mat(TextureKind kind, const Color& base, const Color& accent, double scale = 0.5, double param = 0.01,
          const Color& detail = Color(0.9f, 0.9f, 0.9f)) {
    Material m;
    m.kind = kind;
    m.base = base;
    m.accent = accent;
    m.detail = detail;
    m.scale = scale;
    m.param = param;
    m.seed = rng.Next();
    return scene->AddMaterial(m);
  }

  // Walls, skirting, ceiling, light panels and lights.
  void Shell(bool dim) {
    const double t = 0.2;
    const bool panels = rng.Bernoulli(0.3);
    const Color wall_colour = Pastel(rng);
    const int wall_mat = panels ? Mat(TextureKind::kPanels, wall_colour, wall_colour * 0.6f, rng.Uniform(0.6, 1.2))
                                : Mat(TextureKind::kPlaster, wall_colour, wall_colour, rng.Uniform(0.4, 1.5));
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1), w = x1 - x0, d = y1 - y0;
    scene->AddShape(MakeGroundBox(cx, y0 - t / 2, 0, w + 2 * t, t, height, 0, wall_mat));
    scene->AddShape(MakeGroundBox(cx, y1 + t / 2, 0, w + 2 * t, t, height, 0, wall_mat));
    scene->AddShape(MakeGroundBox(x0 - t / 2, cy, 0, t, d, height, 0, wall_mat));
    scene->AddShape(MakeGroundBox(x1 + t / 2, cy, 0, t, d, height, 0, wall_mat));
    const int ceiling = Mat(TextureKind::kPlaster, Color(0.8f, 0.8f, 0.78f), Color(0.7f, 0.7f, 0.7f), 2.0);
    scene->AddShape(MakeGroundBox(cx, cy, 0, w + 2 * t, d + 2 * t, t, height, ceiling));
    // Skirting boards: a strong horizontal edge whose reflection is on the floor.
    const Color skirt = rng.Bernoulli(0.5) ? Color(0.08f, 0.08f, 0.09f) : Color(0.35f, 0.22f, 0.12f);
    const int skirt_mat = Mat(TextureKind::kPlain, skirt, skirt);
    const double skirt_h = rng.Uniform(0.08, 0.14);
    for (const Wall& wall : walls) AddOnWall(scene, wall, wall.Length() / 2, 0, wall.Length(), skirt_h, 0.02, skirt_mat);
    // Light panels on the ceiling in a grid, point lights under some of them.
    Material panel;
    panel.kind = TextureKind::kPlain;
    panel.base = Color(1.0f, 0.98f, 0.92f);
    panel.emission = dim ? 1.2f : 2.2f;
    const int panel_mat = scene->AddMaterial(panel);
    const double spacing = rng.Uniform(2.2, 3.5);
    const bool long_panels = rng.Bernoulli(0.5);
    const double pw = long_panels ? 1.2 : 0.6, pd = long_panels ? 0.25 : 0.6;
    for (double px = x0 + spacing / 2; px < x1; px += spacing) {
      for (double py = y0 + spacing / 2; py < y1; py += spacing) {
        scene->AddShape(MakeGroundBox(px, py, 0, pw, pd, 0.03, height - 0.03, panel_mat));
      }
    }
    const int num_lights = rng.UniformInt(1, 3);
    const float level = static_cast<float>(dim ? rng.Uniform(0.25, 0.45) : rng.Uniform(0.7, 1.0));
    for (int i = 0; i < num_lights; ++i) {
      PointLight l;
      l.position = Eigen::Vector3d(rng.Uniform(x0 + 0.5, x1 - 0.5), rng.Uniform(y0 + 0.5, y1 - 0.5), height - 0.3);
      const Color tint = Hsv(rng.Uniform(0.05, 0.15), rng.Uniform(0.0, 0.2), 1.0);
      l.intensity = tint * (level * 1.1f / static_cast<float>(num_lights) + 0.2f);
      l.range = std::max(4.0, 0.6 * std::max(w, d));
      scene->lights.push_back(l);
    }
    const float amb = dim ? static_cast<float>(rng.Uniform(0.08, 0.15)) : static_cast<float>(rng.Uniform(0.2, 0.33));
    scene->ambient = Color(amb, amb, amb * 0.97f);
  }

  // Doors, posters and TV panels along the walls.
  void WallDecor(double door_every, double poster_probability, double tv_probability) {
    for (const Wall& wall : walls) {
      const double len = wall.Length();
      double s = rng.Uniform(0.8, door_every);
      while (s < len - 1.0) {
        const double u = rng.Uniform();
        if (u < 0.35) {
          const Color wood = Hsv(rng.Uniform(0.05, 0.1), rng.Uniform(0.3, 0.7), rng.Uniform(0.25, 0.6));
          const Color frame = rng.Bernoulli(0.5) ? Color(0.85f, 0.85f, 0.85f) : Color(0.15f, 0.15f, 0.15f);
          const int m = Mat(TextureKind::kDoor, rng.Bernoulli(0.7) ? wood : Pastel(rng), frame, 0.5, 0.0,
                            Color(0.75f, 0.75f, 0.7f));
          const double dw = rng.Uniform(0.85, 1.1);
          if (s + dw < len - 0.3) AddOnWall(scene, wall, s + dw / 2, 0.0, dw, rng.Uniform(2.0, 2.2), 0.04, m);
          s += dw + rng.Uniform(0.8, door_every);
        } else if (u < 0.35 + poster_probability) {
          const double pw = rng.Uniform(0.5, 1.2), ph = rng.Uniform(0.6, 1.1);
          const int m = Mat(TextureKind::kPoster, RandomColor(rng, 0.1, 0.7, 0.5, 0.95), RandomColor(rng, 0.0, 0.5, 0.05, 0.3),
                            0.5, 0.0, RandomColor(rng));
          if (s + pw < len - 0.3) AddOnWall(scene, wall, s + pw / 2, rng.Uniform(0.9, 1.4), pw, ph, 0.015, m);
          s += pw + rng.Uniform(0.5, 2.0);
        } else if (u < 0.35 + poster_probability + tv_probability) {
          const double tw = rng.Uniform(0.9, 1.5), th = tw * 0.58;
          const int m = Mat(TextureKind::kTvPanel, RandomColor(rng, 0.3, 0.8, 0.3, 0.7), Color(0.95f, 0.95f, 0.9f), 0.5, 0.0,
                            RandomColor(rng, 0.3, 0.8, 0.5, 0.9));
          if (s + tw < len - 0.3) AddOnWall(scene, wall, s + tw / 2, rng.Uniform(1.3, 1.8), tw, th, 0.06, m);
          s += tw + rng.Uniform(0.8, 2.5);
        } else {
          s += rng.Uniform(0.5, 2.0);
        }
      }
    }
  }

  // A random free footprint of size (sx, sy) between the drive area and the walls.
  bool Place(double sx, double sy, double wall_gap, Footprint* out, int tries = 40) {
    for (int i = 0; i < tries; ++i) {
      const double cx = rng.Uniform(x0 + wall_gap + sx / 2, x1 - wall_gap - sx / 2);
      const double cy = rng.Uniform(y0 + wall_gap + sy / 2, y1 - wall_gap - sy / 2);
      Footprint f{cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2};
      const Footprint drive{keep_free.x_min, keep_free.y_min, keep_free.x_max, keep_free.y_max};
      if (f.Overlaps(drive)) continue;
      bool free = true;
      for (const Footprint& t : taken) free = free && !f.Overlaps(t);
      if (!free) continue;
      taken.push_back(f);
      *out = f;
      return true;
    }
    return false;
  }

  void Pillar(double x, double y, double size) {
    const Color c = Pastel(rng);
    const int m = rng.Bernoulli(0.4) ? Mat(TextureKind::kMarble, c, c * 0.5f, 0.3) : Mat(TextureKind::kPlaster, c, c, 0.7);
    if (rng.Bernoulli(0.5)) {
      scene->AddShape(MakeGroundBox(x, y, 0, size, size, height, 0, m));
    } else {
      scene->AddShape(MakeCylinder({x, y, 0}, {x, y, height}, size / 2, m));
    }
    taken.push_back(Footprint{x - size / 2, y - size / 2, x + size / 2, y + size / 2});
  }

  void Plant(const Footprint& f) {
    const double x = 0.5 * (f.x0 + f.x1), y = 0.5 * (f.y0 + f.y1);
    const double r = 0.5 * std::min(f.x1 - f.x0, f.y1 - f.y0);
    const int pot = Mat(TextureKind::kPlain, RandomColor(rng, 0.2, 0.6, 0.2, 0.8), Color(0, 0, 0));
    const int leaves = Mat(TextureKind::kFoliage, Color(0.15f, 0.45f, 0.12f), Color(0.03f, 0.15f, 0.04f));
    const double pot_h = rng.Uniform(0.3, 0.5);
    scene->AddShape(MakeCylinder({x, y, 0}, {x, y, pot_h}, r * 0.6, pot));
    scene->AddShape(MakeSphere({x, y, pot_h + r * 0.9}, r, leaves));
    if (rng.Bernoulli(0.5)) scene->AddShape(MakeSphere({x + r * 0.3, y - r * 0.2, pot_h + r * 1.7}, r * 0.7, leaves));
  }

  void Bench(const Footprint& f) {
    const double x = 0.5 * (f.x0 + f.x1), y = 0.5 * (f.y0 + f.y1);
    const double sx = f.x1 - f.x0, sy = f.y1 - f.y0;
    const Color wood = Hsv(rng.Uniform(0.05, 0.1), rng.Uniform(0.4, 0.7), rng.Uniform(0.3, 0.7));
    const int seat = rng.Bernoulli(0.6) ? Mat(TextureKind::kWood, wood, wood * 0.6f, 0.08, 0.004)
                                        : Mat(TextureKind::kPlain, RandomColor(rng), Color(0, 0, 0));
    const int metal = Mat(TextureKind::kPlain, Color(0.12f, 0.12f, 0.13f), Color(0, 0, 0));
    const double h = rng.Uniform(0.4, 0.48);
    scene->AddShape(MakeGroundBox(x, y, 0, sx, sy, 0.05, h - 0.05, seat));
    const bool along_x = sx > sy;
    for (double side : {-1.0, 1.0}) {
      const double lx = along_x ? x + side * (sx / 2 - 0.1) : x;
      const double ly = along_x ? y : y + side * (sy / 2 - 0.1);
      scene->AddShape(MakeGroundBox(lx, ly, 0, along_x ? 0.05 : sx * 0.9, along_x ? sy * 0.9 : 0.05, h - 0.05, 0, metal));
    }
  }

  void Person(const Footprint& f) {
    const double x = 0.5 * (f.x0 + f.x1), y = 0.5 * (f.y0 + f.y1);
    const int clothes = rng.Bernoulli(0.4) ? Mat(TextureKind::kStripes, RandomColor(rng), RandomColor(rng), 0.12)
                                           : Mat(TextureKind::kPlain, RandomColor(rng), Color(0, 0, 0));
    const int trousers = Mat(TextureKind::kPlain, RandomColor(rng, 0.1, 0.5, 0.1, 0.4), Color(0, 0, 0));
    const int skin = Mat(TextureKind::kPlain, Hsv(rng.Uniform(0.03, 0.09), rng.Uniform(0.3, 0.6), rng.Uniform(0.4, 0.9)),
                         Color(0, 0, 0));
    const double tall = rng.Uniform(1.55, 1.85);
    scene->AddShape(MakeCapsule({x - 0.09, y, 0.05}, {x - 0.09, y, tall * 0.45}, 0.07, trousers));
    scene->AddShape(MakeCapsule({x + 0.09, y, 0.05}, {x + 0.09, y, tall * 0.45}, 0.07, trousers));
    scene->AddShape(MakeCapsule({x, y, tall * 0.52}, {x, y, tall * 0.78}, 0.19, clothes));
    scene->AddShape(MakeSphere({x, y, tall * 0.92}, 0.11, skin));
  }

  void Desk(const Footprint& f) {
    const double x = 0.5 * (f.x0 + f.x1), y = 0.5 * (f.y0 + f.y1);
    const double sx = f.x1 - f.x0, sy = f.y1 - f.y0;
    const Color top = rng.Bernoulli(0.5) ? Hsv(0.08, 0.4, 0.7) : Color(0.85f, 0.85f, 0.83f);
    const int top_mat = Mat(TextureKind::kWood, top, top * 0.7f, 0.15, 0.002);
    const int leg = Mat(TextureKind::kPlain, Color(0.2f, 0.2f, 0.22f), Color(0, 0, 0));
    scene->AddShape(MakeGroundBox(x, y, 0, sx, sy, 0.04, 0.72, top_mat));
    for (double ix : {-1.0, 1.0})
      for (double iy : {-1.0, 1.0})
        scene->AddShape(MakeGroundBox(x + ix * (sx / 2 - 0.05), y + iy * (sy / 2 - 0.05), 0, 0.04, 0.04, 0.72, 0, leg));
    if (rng.Bernoulli(0.6)) {  // a monitor on the desk
      const int screen = Mat(TextureKind::kTvPanel, RandomColor(rng), Color(0.9f, 0.9f, 0.9f), 0.5, 0, RandomColor(rng));
      scene->AddShape(MakeGroundBox(x, y, rng.Uniform(-0.3, 0.3), 0.5, 0.04, 0.32, 0.85, screen));
    }
  }

  void Cabinet(const Footprint& f) {
    const double x = 0.5 * (f.x0 + f.x1), y = 0.5 * (f.y0 + f.y1);
    const Color c = rng.Bernoulli(0.5) ? Pastel(rng) : RandomColor(rng, 0.1, 0.4, 0.2, 0.6);
    const int m = Mat(TextureKind::kPanels, c, c * 0.4f, rng.Uniform(0.3, 0.5));
    scene->AddShape(MakeGroundBox(x, y, 0, f.x1 - f.x0, f.y1 - f.y0, rng.Uniform(0.8, 2.0), 0, m));
  }

  void Bin(const Footprint& f) {
    const double x = 0.5 * (f.x0 + f.x1), y = 0.5 * (f.y0 + f.y1);
    const int m = Mat(TextureKind::kPlain, RandomColor(rng, 0.2, 0.8, 0.3, 0.8), Color(0, 0, 0));
    scene->AddShape(MakeCylinder({x, y, 0}, {x, y, rng.Uniform(0.5, 0.8)}, 0.5 * (f.x1 - f.x0), m));
  }

  // Furniture: `count` random items from the kinds with the given weights.
  void Furnish(int count, double wall_gap, double w_plant, double w_bench, double w_person, double w_desk,
               double w_cabinet, double w_bin) {
    const double total = w_plant + w_bench + w_person + w_desk + w_cabinet + w_bin;
    for (int i = 0; i < count; ++i) {
      double u = rng.Uniform(0, total);
      Footprint f{};
      if ((u -= w_plant) < 0) {
        const double s = rng.Uniform(0.5, 0.8);
        if (Place(s, s, wall_gap, &f)) Plant(f);
      } else if ((u -= w_bench) < 0) {
        const double len = rng.Uniform(1.2, 1.8), dep = rng.Uniform(0.38, 0.45);
        const bool along_x = rng.Bernoulli(0.5);
        if (Place(along_x ? len : dep, along_x ? dep : len, wall_gap, &f)) Bench(f);
      } else if ((u -= w_person) < 0) {
        if (Place(0.45, 0.45, wall_gap, &f)) Person(f);
      } else if ((u -= w_desk) < 0) {
        const bool along_x = rng.Bernoulli(0.5);
        if (Place(along_x ? 1.4 : 0.7, along_x ? 0.7 : 1.4, wall_gap, &f)) Desk(f);
      } else if ((u -= w_cabinet) < 0) {
        const bool along_x = rng.Bernoulli(0.5);
        const double w = rng.Uniform(0.6, 1.0);
        if (Place(along_x ? w : 0.45, along_x ? 0.45 : w, wall_gap, &f)) Cabinet(f);
      } else {
        if (Place(0.4, 0.4, wall_gap, &f)) Bin(f);
      }
    }
  }
};

}  // namespace

std::string SceneKindToString(SceneKind kind) {
  switch (kind) {
    case SceneKind::kHall: return "hall";
    case SceneKind::kCorridor: return "corridor";
    case SceneKind::kOffice: return "office";
  }
  return "?";
}

SceneKind SceneKindFromString(const std::string& name) {
  for (SceneKind k : AllSceneKinds())
    if (SceneKindToString(k) == name) return k;
  throw UsageError("unknown scene kind '" + name + "' (expected " + JoinNames(AllSceneKinds(), SceneKindToString) + ")");
}

std::vector<SceneKind> AllSceneKinds() { return {SceneKind::kHall, SceneKind::kCorridor, SceneKind::kOffice}; }

std::string ObstacleTypeToString(ObstacleType type) {
  switch (type) {
    case ObstacleType::kPhone: return "phone";
    case ObstacleType::kWallet: return "wallet";
    case ObstacleType::kBox: return "box";
    case ObstacleType::kBottle: return "bottle";
    case ObstacleType::kCable: return "cable";
    case ObstacleType::kStool: return "stool";
  }
  return "?";
}

ObstacleType ObstacleTypeFromString(const std::string& name) {
  for (ObstacleType t : AllObstacleTypes())
    if (ObstacleTypeToString(t) == name) return t;
  throw UsageError("unknown obstacle type '" + name + "' (expected " +
                   JoinNames(AllObstacleTypes(), ObstacleTypeToString) + ")");
}

std::vector<ObstacleType> AllObstacleTypes() {
  return {ObstacleType::kPhone, ObstacleType::kWallet, ObstacleType::kBox,
          ObstacleType::kBottle, ObstacleType::kCable, ObstacleType::kStool};
}

bool SceneGeneratorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (kinds.empty()) return fail("no scene kinds to draw from");
  if (floor_families.empty()) return fail("no floor families to draw from");
  if (!(reflection_min >= 0 && reflection_max >= reflection_min && reflection_max < 1))
    return fail("need 0 <= reflection_min <= reflection_max < 1");
  if (!(dim_probability >= 0 && dim_probability <= 1)) return fail("dim_probability must be in [0, 1]");
  if (!(glossy_probability >= 0 && glossy_probability <= 1)) return fail("glossy_probability must be in [0, 1]");
  if (!(max_gloss_roughness >= 0 && max_gloss_roughness < 0.5)) return fail("max_gloss_roughness must be in [0, 0.5)");
  return true;
}

bool ObstacleOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (types.empty()) return fail("no obstacle types to draw from");
  if (min_count < 0 || max_count < min_count || max_count > 200) return fail("need 0 <= min_count <= max_count <= 200");
  if (!(floor_like_probability >= 0 && floor_like_probability <= 1)) return fail("floor_like_probability must be in [0, 1]");
  if (!(min_distance > 0 && max_distance >= min_distance)) return fail("need 0 < min_distance <= max_distance");
  return true;
}

std::string SceneName(int number, SceneKind kind, FloorFamily family) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%02d", number);
  return std::string(buf) + "_" + Capitalised(SceneKindToString(kind)) + "_" + Capitalised(FloorFamilyToString(family));
}

Material MakeFloorMaterial(FloorFamily family, SimRng& rng) {
  Material m;
  m.seed = rng.Next();
  switch (family) {
    case FloorFamily::kTiles: {
      m.kind = TextureKind::kTiles;
      m.base = rng.Bernoulli(0.5) ? Hsv(rng.Uniform(), rng.Uniform(0.0, 0.25), rng.Uniform(0.45, 0.85))
                                  : Hsv(rng.Uniform(0.05, 0.12), rng.Uniform(0.1, 0.4), rng.Uniform(0.3, 0.7));
      const bool dark_grout = rng.Bernoulli(0.6);
      m.accent = dark_grout ? Color(m.base * 0.35f) : Color(m.base * 0.3f + Color(0.6f, 0.6f, 0.6f));
      m.scale = rng.Pick(std::vector<double>{0.3, 0.4, 0.5, 0.6, 0.8});
      m.param = rng.Uniform(0.004, 0.01);
      break;
    }
    case FloorFamily::kMarble: {
      m.kind = TextureKind::kMarble;
      m.base = Hsv(rng.Uniform(), rng.Uniform(0.0, 0.2), rng.Uniform(0.5, 0.85));
      m.accent = rng.Bernoulli(0.7) ? Color(m.base * 0.45f) : Hsv(rng.Uniform(), 0.3, 0.3);
      m.scale = rng.Uniform(0.3, 0.8);
      break;
    }
    case FloorFamily::kWood: {
      m.kind = TextureKind::kWood;
      m.base = Hsv(rng.Uniform(0.05, 0.11), rng.Uniform(0.35, 0.7), rng.Uniform(0.35, 0.75));
      m.accent = m.base * 0.55f;
      m.scale = rng.Uniform(0.1, 0.2);
      m.param = rng.Uniform(0.002, 0.004);
      break;
    }
    case FloorFamily::kPlain: {
      m.kind = TextureKind::kTerrazzo;
      m.base = Hsv(rng.Uniform(), rng.Uniform(0.0, 0.3), rng.Uniform(0.35, 0.8));
      m.accent = m.base * 0.5f;
      m.detail = m.base * 0.6f + Color(0.35f, 0.35f, 0.35f);
      m.scale = rng.Uniform(0.5, 1.5);
      break;
    }
  }
  return m;
}

Room GenerateRoom(const SceneGeneratorOptions& options, int number, SimRng& rng) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  const SceneKind kind = rng.Pick(options.kinds);
  const FloorFamily family = rng.Pick(options.floor_families);
  return GenerateRoomOf(options, number, kind, family, rng);
}

Room GenerateRoomOf(const SceneGeneratorOptions& options, int number, SceneKind kind, FloorFamily family,
                    SimRng& rng) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  Room room;
  room.kind = kind;
  Scene& scene = room.scene;
  scene.name = SceneName(number, kind, family);
  scene.floor_family = family;
  scene.floor = MakeFloorMaterial(family, rng);
  scene.reflection_strength = rng.Uniform(options.reflection_min, options.reflection_max);
  scene.gloss_roughness =
      rng.Bernoulli(options.glossy_probability) ? rng.Uniform(0.3, 1.0) * options.max_gloss_roughness : 0.0;
  const bool dim = rng.Bernoulli(options.dim_probability);
  scene.background = Color(0.05f, 0.05f, 0.05f);

  double w = 0, d = 0, h = 0;
  switch (kind) {
    case SceneKind::kHall: w = rng.Uniform(12, 20), d = rng.Uniform(10, 16), h = rng.Uniform(3.5, 5.0); break;
    case SceneKind::kCorridor: w = rng.Uniform(20, 36), d = rng.Uniform(2.4, 3.6), h = rng.Uniform(2.6, 3.2); break;
    case SceneKind::kOffice: w = rng.Uniform(7, 11), d = rng.Uniform(6, 9), h = rng.Uniform(2.7, 3.0); break;
  }
  RoomBuilder b(&scene, rng, -w / 2, -d / 2, w / 2, d / 2, h);
  b.Shell(dim);
  switch (kind) {
    case SceneKind::kHall: {
      room.drive_area = DriveArea{-w / 2 + 3.0, w / 2 - 3.0, -d / 2 + 3.0, d / 2 - 3.0};
      room.path_margin = 0.6;
      b.keep_free = DriveArea{room.drive_area.x_min - 0.4, room.drive_area.x_max + 0.4, room.drive_area.y_min - 0.4,
                              room.drive_area.y_max + 0.4};
      // Two rows of pillars along x, just outside the drive area.
      const double size = rng.Uniform(0.4, 0.7), spacing = rng.Uniform(3.0, 4.5);
      for (double side : {-1.0, 1.0}) {
        const double py = side * (b.keep_free.y_max + size / 2 + rng.Uniform(0.1, 0.6));
        if (std::abs(py) > d / 2 - 0.8) continue;
        for (double px = -w / 2 + rng.Uniform(1.5, 3.0); px < w / 2 - 1.5; px += spacing) b.Pillar(px, py, size);
      }
      b.WallDecor(5.0, 0.35, 0.15);
      b.Furnish(rng.UniformInt(8, 14), 0.2, 3, 3, 4, 0, 1, 1);
      break;
    }
    case SceneKind::kCorridor: {
      room.drive_area = DriveArea{-w / 2 + 1.5, w / 2 - 1.5, -d / 2 + 0.55, d / 2 - 0.55};
      room.path_margin = 0.3;
      room.has_preferred_yaw = true;
      room.preferred_yaw = 0.0;
      b.keep_free = room.drive_area;
      b.WallDecor(3.5, 0.4, 0.1);
      // Items against the walls: benches, plants, bins, people.
      b.Furnish(rng.UniformInt(4, 9), 0.02, 3, 3, 3, 0, 1, 2);
      break;
    }
    case SceneKind::kOffice: {
      room.drive_area = DriveArea{-w / 2 + 1.8, w / 2 - 1.8, -d / 2 + 1.8, d / 2 - 1.8};
      room.path_margin = 0.4;
      b.keep_free = DriveArea{room.drive_area.x_min - 0.2, room.drive_area.x_max + 0.2, room.drive_area.y_min - 0.2,
                              room.drive_area.y_max + 0.2};
      b.WallDecor(4.0, 0.3, 0.2);
      b.Furnish(rng.UniformInt(6, 11), 0.05, 2, 0, 2, 4, 3, 1);
      break;
    }
  }
  return room;
}

Room GenerateEmptyRoom(double w, double d, double h, FloorFamily family, double reflection_strength, SimRng& rng) {
  Room room;
  room.kind = SceneKind::kOffice;
  Scene& scene = room.scene;
  scene.name = SceneName(0, SceneKind::kOffice, family);
  scene.floor_family = family;
  scene.floor = MakeFloorMaterial(family, rng);
  scene.reflection_strength = reflection_strength;
  RoomBuilder b(&scene, rng, -w / 2, -d / 2, w / 2, d / 2, h);
  b.Shell(false);
  b.WallDecor(4.0, 0.4, 0.1);
  room.drive_area = DriveArea{-w / 2 + 1.0, w / 2 - 1.0, -d / 2 + 1.0, d / 2 - 1.0};
  room.path_margin = 0.3;
  return room;
}

namespace {

int ObstacleMaterial(Scene* scene, SimRng& rng, double floor_like_probability, TextureKind kind = TextureKind::kPlain) {
  Material m;
  m.kind = kind;
  m.seed = rng.Next();
  if (rng.Bernoulli(floor_like_probability)) {
    const float k = static_cast<float>(rng.Uniform(0.75, 1.25));
    m.base = (scene->floor.base * k).cwiseMin(1.0f);
  } else {
    m.base = RandomColor(rng, 0.2, 1.0, 0.15, 0.95);
  }
  m.accent = RandomColor(rng, 0.2, 1.0, 0.2, 0.9);
  m.scale = rng.Uniform(0.02, 0.06);
  return scene->AddMaterial(m);
}

}  // namespace

ObstacleInfo AddObstacle(ObstacleType type, double x, double y, double yaw, int label, Scene* scene, SimRng& rng) {
  ORG_CHECK(label >= 2 && label <= 255) << "obstacle label " << label;
  ObstacleInfo info;
  info.label = label;
  info.type = ObstacleTypeToString(type);
  const double flp = 0.25;
  const double c = std::cos(yaw), s = std::sin(yaw);
  switch (type) {
    case ObstacleType::kPhone: {
      Material m;
      m.kind = TextureKind::kScreen;
      m.base = Color(0.02f, 0.02f, 0.03f);
      m.accent = RandomColor(rng, 0.0, 0.6, 0.3, 0.9);
      const int mat = scene->AddMaterial(m);
      const double sx = rng.Uniform(0.07, 0.085), sy = rng.Uniform(0.14, 0.165), sz = rng.Uniform(0.008, 0.011);
      scene->AddShape(MakeGroundBox(x, y, yaw, sx, sy, sz, 0, mat, label));
      info.centre = {x, y, sz / 2};
      info.size = sy;
      break;
    }
    case ObstacleType::kWallet: {
      const int mat = ObstacleMaterial(scene, rng, flp);
      const double sx = rng.Uniform(0.09, 0.12), sy = rng.Uniform(0.08, 0.1), sz = rng.Uniform(0.015, 0.025);
      scene->AddShape(MakeGroundBox(x, y, yaw, sx, sy, sz, 0, mat, label));
      info.centre = {x, y, sz / 2};
      info.size = sx;
      break;
    }
    case ObstacleType::kBox: {
      const int mat = ObstacleMaterial(scene, rng, flp, rng.Bernoulli(0.3) ? TextureKind::kStripes : TextureKind::kPlain);
      const double sx = rng.Uniform(0.06, 0.3), sy = rng.Uniform(0.06, 0.3), sz = rng.Uniform(0.04, 0.25);
      scene->AddShape(MakeGroundBox(x, y, yaw, sx, sy, sz, 0, mat, label));
      info.centre = {x, y, sz / 2};
      info.size = std::max({sx, sy, sz});
      break;
    }
    case ObstacleType::kBottle: {
      const int mat = ObstacleMaterial(scene, rng, flp);
      const double r = rng.Uniform(0.03, 0.045), len = rng.Uniform(0.12, 0.22);
      const Eigen::Vector3d axis(c, s, 0);
      const Eigen::Vector3d centre(x, y, r);
      scene->AddShape(MakeCapsule(centre - 0.5 * len * axis, centre + 0.5 * len * axis, r, mat, label));
      // Neck and cap.
      const int cap = ObstacleMaterial(scene, rng, 0.0);
      const Eigen::Vector3d neck0 = centre + (0.5 * len + r * 0.6) * axis;
      scene->AddShape(MakeCylinder(neck0, neck0 + 0.05 * axis, r * 0.4, cap, label));
      info.centre = centre;
      info.size = len + 2 * r + 0.05;
      break;
    }
    case ObstacleType::kCable: {
      const int mat = ObstacleMaterial(scene, rng, 0.1);
      const double r = rng.Uniform(0.006, 0.012);
      const int links = rng.UniformInt(4, 8);
      double heading = yaw, px = x, py = y;
      Aabb extent;
      for (int i = 0; i < links; ++i) {
        const double len = rng.Uniform(0.05, 0.1);
        const double nx = px + len * std::cos(heading), ny = py + len * std::sin(heading);
        scene->AddShape(MakeCapsule({px, py, r}, {nx, ny, r}, r, mat, label));
        extent.Extend(Eigen::Vector3d(px, py, r));
        extent.Extend(Eigen::Vector3d(nx, ny, r));
        px = nx, py = ny;
        heading += rng.Uniform(-0.7, 0.7);
      }
      info.centre = extent.Centre();
      info.size = (extent.max - extent.min).norm();
      break;
    }
    case ObstacleType::kStool: {
      const int mat = ObstacleMaterial(scene, rng, flp);
      const int leg_mat = ObstacleMaterial(scene, rng, 0.0);
      const double r = rng.Uniform(0.1, 0.15), top = rng.Uniform(0.18, 0.3), leg_r = rng.Uniform(0.008, 0.013);
      scene->AddShape(MakeCylinder({x, y, top - 0.03}, {x, y, top}, r, mat, label));
      const int legs = rng.UniformInt(3, 4);
      for (int i = 0; i < legs; ++i) {
        const double a = yaw + 2 * kPi * i / legs;
        const double lx = x + 0.75 * r * std::cos(a), ly = y + 0.75 * r * std::sin(a);
        scene->AddShape(MakeCylinder({lx, ly, 0}, {lx, ly, top - 0.03}, leg_r, leg_mat, label));
      }
      info.centre = {x, y, top / 2};
      info.size = std::max(2 * r, top);
      break;
    }
  }
  scene->obstacles.push_back(info);
  return info;
}

std::vector<ObstacleInfo> AddObstacles(const ObstacleOptions& options, const std::vector<Rigid3>& odom_from_camera,
                                       double hfov, const DriveArea& area, Scene* scene, SimRng& rng) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  ORG_CHECK(!odom_from_camera.empty()) << "no camera poses to place obstacles in view of";
  std::vector<ObstacleInfo> placed;
  const int count = rng.UniformInt(options.min_count, options.max_count);
  const int first_label = 2 + static_cast<int>(scene->obstacles.size());
  for (int k = 0; k < count; ++k) {
    const ObstacleType type = rng.Pick(options.types);
    for (int attempt = 0; attempt < 50; ++attempt) {
      // In front of the camera of a frame from the first two thirds.
      const int frame = rng.UniformInt(0, std::max(0, static_cast<int>(odom_from_camera.size() * 2 / 3) - 1));
      const Rigid3& cam = odom_from_camera[frame];
      Eigen::Vector3d forward = cam.rotation * Eigen::Vector3d::UnitZ();
      forward.z() = 0;
      if (forward.norm() < 1e-6) continue;
      forward.normalize();
      const Eigen::Vector3d left(-forward.y(), forward.x(), 0);
      const double dist = rng.Uniform(options.min_distance, options.max_distance);
      const double lateral = rng.Uniform(-0.7, 0.7) * dist * std::tan(0.5 * hfov);
      const Eigen::Vector3d p = cam.translation + dist * forward + lateral * left;
      if (!area.Contains(p.x(), p.y(), 0.15)) continue;
      bool free = true;
      for (const ObstacleInfo& o : scene->obstacles) {
        free = free && (o.centre.head<2>() - p.head<2>()).norm() > 0.5 * o.size + 0.35;
      }
      if (!free) continue;
      placed.push_back(AddObstacle(type, p.x(), p.y(), rng.Uniform(-kPi, kPi), first_label + static_cast<int>(placed.size()),
                                   scene, rng));
      break;
    }
  }
  return placed;
}

}  // namespace org::sim
