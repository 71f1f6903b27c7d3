// Object-id images from the renderer: one id per object from the primary
// ray, the floor 1 whatever it reflects, the same ids in every frame.

#include <map>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim/renderer.h"
#include "sim/rig.h"
#include "sim/sim_sequence.h"

namespace org::sim {
namespace {

// A lit room corner: a wall 3 m ahead (label 0), a cabinet standing against
// it (label 0, the furniture the label image cannot tell from the wall) and
// a box obstacle (label 2) in front of both, on a mirror floor.
struct WallScene {
  Scene scene;
  CalibrationBundle rig;
  int wall = -1, cabinet = -1, box = -1;  // shape indices
};

WallScene MakeWallScene() {
  WallScene w;
  SimRng rng(5);
  Material grey;
  grey.base = Color(0.6f, 0.6f, 0.55f);
  const int wall_mat = w.scene.AddMaterial(grey);
  grey.base = Color(0.3f, 0.35f, 0.5f);
  const int cabinet_mat = w.scene.AddMaterial(grey);
  grey.base = Color(0.8f, 0.3f, 0.1f);
  const int box_mat = w.scene.AddMaterial(grey);
  w.scene.floor.kind = TextureKind::kTiles;
  w.scene.reflection_strength = 0.6;
  w.wall = w.scene.AddShape(MakeGroundBox(3.1, 0, 0, 0.2, 8, 3, 0, wall_mat));
  w.cabinet = w.scene.AddShape(MakeGroundBox(2.75, 0.5, 0, 0.5, 0.8, 1.2, 0, cabinet_mat));
  w.box = w.scene.AddShape(MakeGroundBox(1.6, -0.1, 0.3, 0.25, 0.25, 0.2, 0, box_mat, 2));
  w.scene.lights.push_back(PointLight{Eigen::Vector3d(1, 0, 2.5), Color(1, 1, 1), 5.0});
  w.scene.Build();
  w.rig = MakeRigBundle(MakeCamera(160, 100, 1.2, "none", rng), BaseFromCamera(0.5, 0.2, 0.0));
  return w;
}

RenderedView Render(const WallScene& w, double x, double yaw) {
  return RenderView(w.scene, w.rig.camera, PlanarPose(x, 0, yaw) * w.rig.base_from_camera, RenderOptions());
}

// Pixels per object id.
std::map<uint16_t, int> Counts(const cv::Mat& ids) {
  std::map<uint16_t, int> counts;
  for (auto it = ids.begin<uint16_t>(); it != ids.end<uint16_t>(); ++it) ++counts[*it];
  return counts;
}

TEST(RenderedObjectIds, BoxWallFurnitureAndFloorApart) {
  const WallScene w = MakeWallScene();
  const RenderedView v = Render(w, 0, 0);
  ASSERT_EQ(v.object_ids.type(), CV_16UC1);
  ASSERT_EQ(v.object_ids.size(), v.label.size());
  const uint16_t wall = w.scene.ObjectIdOf(w.wall), cabinet = w.scene.ObjectIdOf(w.cabinet),
                 box = w.scene.ObjectIdOf(w.box);
  EXPECT_EQ(std::set<uint16_t>({1, wall, cabinet, box}).size(), 4u);
  for (int y = 0; y < v.label.rows; ++y) {
    for (int x = 0; x < v.label.cols; ++x) {
      const uint8_t l = v.label.at<uint8_t>(y, x);
      const uint16_t id = v.object_ids.at<uint16_t>(y, x);
      // The floor (with the box's and the wall's reflections in it) is 1, and only it.
      ASSERT_EQ(l == 1, id == 1) << x << "," << y;
      ASSERT_EQ(l == 2, id == box) << x << "," << y;
    }
  }
  const std::map<uint16_t, int> counts = Counts(v.object_ids);
  EXPECT_GT(counts.count(box) ? counts.at(box) : 0, 100);
  EXPECT_GT(counts.count(wall) ? counts.at(wall) : 0, 1000);
  EXPECT_GT(counts.count(cabinet) ? counts.at(cabinet) : 0, 200);
  // The cabinet stands before the wall: label 0 on both sides of its outline,
  // two ids across it.
  int cabinet_wall_edges = 0;
  for (int y = 0; y < v.label.rows; ++y) {
    for (int x = 0; x + 1 < v.label.cols; ++x) {
      const uint16_t a = v.object_ids.at<uint16_t>(y, x), b = v.object_ids.at<uint16_t>(y, x + 1);
      cabinet_wall_edges += (a == wall && b == cabinet) || (a == cabinet && b == wall);
    }
  }
  EXPECT_GT(cabinet_wall_edges, 10);
}

TEST(RenderedObjectIds, SameIdsInEveryFrame) {
  const WallScene w = MakeWallScene();
  const RenderedView a = Render(w, 0, 0), b = Render(w, 0.3, 0.08);
  const std::map<uint16_t, int> ca = Counts(a.object_ids), cb = Counts(b.object_ids);
  for (const uint16_t id : {uint16_t{1}, w.scene.ObjectIdOf(w.wall), w.scene.ObjectIdOf(w.cabinet),
                            w.scene.ObjectIdOf(w.box)}) {
    EXPECT_GT(ca.count(id) ? ca.at(id) : 0, 50) << id;
    EXPECT_GT(cb.count(id) ? cb.at(id) : 0, 50) << id;
  }
  EXPECT_NE(cv::norm(a.object_ids, b.object_ids, cv::NORM_L1), 0.0);  // the view did change
}

TEST(RenderedObjectIds, OneIdPerObstacleInstanceThroughASequence) {
  // A bottle (capsule + cap), a cable (a chain of capsules) and a box in a
  // generated corridor: each obstacle is one id, kept from frame to frame.
  SimSequenceSpec spec;
  spec.width = 160;
  spec.height = 90;
  spec.frames = 3;
  spec.step = 0.15;
  spec.obstacle_distance = 1.2;
  spec.obstacles = {ObstacleType::kBottle, ObstacleType::kCable, ObstacleType::kBox};
  const SimSequence seq = RenderSimSequence(spec);
  ASSERT_EQ(seq.object_ids.size(), 3u);
  std::map<int, std::set<uint16_t>> first;
  for (size_t f = 0; f < seq.object_ids.size(); ++f) {
    std::map<int, std::set<uint16_t>> ids_of_label;
    for (int y = 0; y < spec.height; ++y) {
      for (int x = 0; x < spec.width; ++x) {
        const int l = seq.labels[f].at<uint8_t>(y, x);
        if (l >= 2) ids_of_label[l].insert(seq.object_ids[f].at<uint16_t>(y, x));
      }
    }
    EXPECT_EQ(ids_of_label.size(), 3u) << "frame " << f;
    for (const auto& [label, ids] : ids_of_label) EXPECT_EQ(ids.size(), 1u) << "label " << label << " frame " << f;
    if (f == 0) first = ids_of_label;
    EXPECT_EQ(ids_of_label, first) << "frame " << f;
  }
}

}  // namespace
}  // namespace org::sim
