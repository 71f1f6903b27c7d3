#pragma once

// Random indoor scenes from a seed: halls, corridors and offices with a
// glossy floor, textured walls and the things whose reflections lie on the
// floor (doors, posters, TV panels, pillars, plants, benches, person-sized
// columns, desks, cabinets), lit by 1-3 point lights under ceiling light
// panels; and the small obstacles placed on the floor per sequence.
//
// Geometry: the world frame is the odometry frame (z up, floor z = 0). Each
// room keeps a rectangular drive area free of furniture, where the robot
// drives and the obstacles lie; furniture stands between it and the walls.
//
// Kinds: hall 12-20 x 10-16 m, 3.5-5 m high, pillars in rows; corridor
// 20-36 m long, 2.4-3.6 m wide, doors and posters along both walls; office
// 7-11 x 6-9 m with desks, cabinets and a TV panel.
// Obstacles (2-30 cm): phone and wallet (thin boxes), box, bottle lying down
// (capsule), cable (chain of thin capsules), stool (seat on thin legs), in
// random colours, a quarter of them close to the floor's own colour.

#include <string>
#include <vector>

#include "core/rigid3.h"
#include "sim/sampling.h"
#include "sim/scene.h"
#include "sim/trajectory.h"

namespace org::sim {

enum class SceneKind { kHall, kCorridor, kOffice };
std::string SceneKindToString(SceneKind kind);   // "hall", "corridor", "office"
SceneKind SceneKindFromString(const std::string& name);  // throws UsageError
std::vector<SceneKind> AllSceneKinds();

enum class ObstacleType { kPhone, kWallet, kBox, kBottle, kCable, kStool };
std::string ObstacleTypeToString(ObstacleType type);  // "phone", "wallet", "box", "bottle", "cable", "stool"
ObstacleType ObstacleTypeFromString(const std::string& name);  // throws UsageError
std::vector<ObstacleType> AllObstacleTypes();

struct SceneGeneratorOptions {
  std::vector<SceneKind> kinds = AllSceneKinds();              // drawn uniformly
  std::vector<FloorFamily> floor_families = AllFloorFamilies();  // drawn uniformly
  double reflection_min = 0.1;       // floor reflection strength range
  double reflection_max = 0.7;
  double dim_probability = 0.2;      // scenes lit at ~40 %
  double glossy_probability = 0.3;   // scenes with a blurred (glossy) mirror
  double max_gloss_roughness = 0.025;  // rad, std of the reflected ray jitter

  bool Check(std::string* why) const;
};

// A generated room before obstacles: its scene (BVH not built yet), the
// drive area and the path margin to use in it.
struct Room {
  Scene scene;
  SceneKind kind = SceneKind::kHall;
  DriveArea drive_area;
  double path_margin = 0.8;
  // Preferred start heading (corridors: along the corridor), NaN = any.
  double preferred_yaw = 0.0;
  bool has_preferred_yaw = false;
};

// "<NN>_<Kind>_<Family>", e.g. "03_Corridor_Tiles" (number from 1).
std::string SceneName(int number, SceneKind kind, FloorFamily family);

// One random room; `number` only names it.
Room GenerateRoom(const SceneGeneratorOptions& options, int number, SimRng& rng);
// The same with kind and floor family fixed (reflection etc. still drawn).
Room GenerateRoomOf(const SceneGeneratorOptions& options, int number, SceneKind kind, FloorFamily family,
                    SimRng& rng);

// A room of w x d x h metres centred on the origin with walls, lights, wall
// decorations and no furniture (calibration recordings); drive area = the
// room minus 1 m.
Room GenerateEmptyRoom(double w, double d, double h, FloorFamily family, double reflection_strength, SimRng& rng);

// A floor material of the given family.
Material MakeFloorMaterial(FloorFamily family, SimRng& rng);

struct ObstacleOptions {
  std::vector<ObstacleType> types = AllObstacleTypes();
  int min_count = 1;                    // obstacles per sequence
  int max_count = 4;
  double floor_like_probability = 0.25;  // colour close to the floor's
  double min_distance = 1.0;            // m ahead of the camera of a chosen frame
  double max_distance = 3.5;

  bool Check(std::string* why) const;
};

// Adds one obstacle of `type` lying on the floor at (x, y) with heading
// `yaw`, with instance label `label` (>= 2); returns what was placed.
ObstacleInfo AddObstacle(ObstacleType type, double x, double y, double yaw, int label, Scene* scene,
                         SimRng& rng);

// Adds min..max obstacles on the floor inside `area`, each in front of the
// camera of a random frame (so that it is seen), not overlapping each other.
// `odom_from_camera` are the sequence's camera poses, `hfov` its horizontal
// field of view (rad). Labels count from 2.
std::vector<ObstacleInfo> AddObstacles(const ObstacleOptions& options, const std::vector<Rigid3>& odom_from_camera,
                                       double hfov, const DriveArea& area, Scene* scene, SimRng& rng);

}  // namespace org::sim
