#include "sim/shapes.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/bvh.h"
#include "sim/sampling.h"

namespace org::sim {
namespace {

Ray MakeRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d) { return Ray{o, d.normalized()}; }

TEST(Shapes, BoxEntryDistanceNormalAndTexture) {
  const Shape box = MakeGroundBox(2.0, 0.0, 0.0, 0.4, 0.6, 0.2, 0.0, 0);
  const auto hit = IntersectShape(box, MakeRay({0, 0, 0.1}, {1, 0, 0}), 1e-9, 1e9);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 1.8, 1e-12);
  EXPECT_NEAR(hit->normal.x(), -1.0, 1e-12);
  // Face -x: (u, v) = (y + 0.3, z + 0.1) in the local frame.
  EXPECT_NEAR(hit->tex.u, 0.3, 1e-12);
  EXPECT_NEAR(hit->tex.v, 0.1, 1e-12);
  EXPECT_FALSE(IntersectShape(box, MakeRay({0, 0, 0.3}, {1, 0, 0}), 1e-9, 1e9));  // above it
  EXPECT_FALSE(IntersectShape(box, MakeRay({0, 0, 0.1}, {1, 0, 0}), 1e-9, 1.5));  // beyond t_max
}

TEST(Shapes, SphereCylinderCapsuleAgreeWithGeometry) {
  const Shape sphere = MakeSphere({0, 0, 1}, 0.5, 0);
  auto hit = IntersectShape(sphere, MakeRay({0, -3, 1}, {0, 1, 0}), 1e-9, 1e9);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 2.5, 1e-12);
  const Shape cyl = MakeCylinder({0, 0, 0}, {0, 0, 1}, 0.2, 0);
  hit = IntersectShape(cyl, MakeRay({-1, 0, 0.5}, {1, 0, 0}), 1e-9, 1e9);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 0.8, 1e-12);
  hit = IntersectShape(cyl, MakeRay({0.05, 0, 3}, {0, 0, -1}), 1e-9, 1e9);  // top cap
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 2.0, 1e-12);
  EXPECT_NEAR(hit->normal.z(), 1.0, 1e-12);
  // Capsule lying along x at height r: its end cap reaches 0.1 beyond the segment.
  const Shape cap = MakeCapsule({0, 0, 0.1}, {1, 0, 0.1}, 0.1, 0);
  hit = IntersectShape(cap, MakeRay({-2, 0, 0.1}, {1, 0, 0}), 1e-9, 1e9);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 1.9, 1e-12);
  hit = IntersectShape(cap, MakeRay({0.5, 0, 2}, {0, 0, -1}), 1e-9, 1e9);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 1.8, 1e-12);
}

TEST(Bvh, ClosestAndAnyMatchBruteForce) {
  SimRng rng(7);
  std::vector<Shape> shapes;
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d c(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(0, 2));
    switch (i % 4) {
      case 0: shapes.push_back(MakeGroundBox(c.x(), c.y(), rng.Uniform(-3, 3), 0.3, 0.5, 0.4, c.z(), 0)); break;
      case 1: shapes.push_back(MakeSphere(c, 0.3, 0)); break;
      case 2: shapes.push_back(MakeCylinder(c, c + Eigen::Vector3d(0.2, 0.1, 0.5), 0.1, 0)); break;
      default: shapes.push_back(MakeCapsule(c, c + Eigen::Vector3d(0.5, 0, 0), 0.08, 0)); break;
    }
  }
  Bvh bvh;
  bvh.Build(shapes);
  int hits = 0;
  for (int k = 0; k < 500; ++k) {
    const Ray ray = MakeRay({rng.Uniform(-6, 6), rng.Uniform(-6, 6), rng.Uniform(0, 2)},
                            {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-0.3, 0.3)});
    double best = 1e9;
    int best_shape = -1;
    for (size_t s = 0; s < shapes.size(); ++s) {
      if (auto h = IntersectShape(shapes[s], ray, 1e-9, best)) best = h->t, best_shape = static_cast<int>(s);
    }
    const auto found = bvh.Closest(shapes, ray, 1e-9, 1e9);
    ASSERT_EQ(found.has_value(), best_shape >= 0);
    EXPECT_EQ(bvh.Any(shapes, ray, 1e-9, 1e9), best_shape >= 0);
    if (found) {
      ++hits;
      EXPECT_EQ(found->shape, best_shape);
      EXPECT_NEAR(found->hit.t, best, 1e-12);
    }
  }
  EXPECT_GT(hits, 20);
}

// Brute-force closest hit over `candidates` (index into shapes), -1 for none.
int BruteClosest(const std::vector<Shape>& shapes, const std::vector<int>& candidates, const Ray& ray) {
  double best = 1e9;
  int best_shape = -1;
  for (int s : candidates) {
    if (auto h = IntersectShape(shapes[s], ray, 1e-9, best)) best = h->t, best_shape = s;
  }
  return best_shape;
}

TEST(Bvh, SubsetTreeSeesOnlyItsShapesAndReportsTheirIndices) {
  SimRng rng(11);
  std::vector<Shape> shapes;
  std::vector<int> odd;
  for (int i = 0; i < 80; ++i) {
    const Eigen::Vector3d c(rng.Uniform(-4, 4), rng.Uniform(-4, 4), rng.Uniform(0, 2));
    shapes.push_back(i % 3 == 0 ? MakeSphere(c, 0.35, 0) : MakeGroundBox(c.x(), c.y(), rng.Uniform(-3, 3), 0.5, 0.4, 0.6, c.z(), 0));
    if (i % 2 == 1) odd.push_back(i);
  }
  Bvh bvh;
  bvh.Build(shapes, odd);
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    const Ray ray = MakeRay({rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(0, 2)},
                            {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-0.3, 0.3)});
    const int expected = BruteClosest(shapes, odd, ray);
    const auto found = bvh.Closest(shapes, ray, 1e-9, 1e9);
    ASSERT_EQ(found.has_value(), expected >= 0);
    EXPECT_EQ(bvh.Any(shapes, ray, 1e-9, 1e9), expected >= 0);
    if (found) {
      ++hits;
      EXPECT_EQ(found->shape, expected);  // an odd index: even shapes are not in the tree
    }
  }
  EXPECT_GT(hits, 20);
}

TEST(Bvh, RoomWithWallsAndALongRowStaysExact) {
  // Room-sized walls and ceiling around 600 small boxes in a row (a tree the
  // SAH would make deep): every query must still match brute force.
  std::vector<Shape> shapes;
  shapes.push_back(MakeGroundBox(0, -5.1, 0, 20, 0.2, 3, 0, 0));
  shapes.push_back(MakeGroundBox(0, 5.1, 0, 20, 0.2, 3, 0, 0));
  shapes.push_back(MakeGroundBox(-10.1, 0, 0, 0.2, 10, 3, 0, 0));
  shapes.push_back(MakeGroundBox(10.1, 0, 0, 0.2, 10, 3, 0, 0));
  shapes.push_back(MakeGroundBox(0, 0, 0, 20.4, 10.4, 0.2, 3, 0));
  shapes.push_back(MakeGroundBox(0, 0, 0, 20.4, 10.4, 0.2, -0.2, 0));
  for (int i = 0; i < 600; ++i) shapes.push_back(MakeGroundBox(-9 + 0.03 * i, 0.01 * (i % 7), 0, 0.01, 0.01, 0.02 + 0.001 * (i % 5), 0, 0));
  std::vector<int> all(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) all[i] = static_cast<int>(i);
  Bvh bvh;
  bvh.Build(shapes);
  SimRng rng(12);
  int small = 0;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d origin(rng.Uniform(-9, 9), rng.Uniform(-4, 4), rng.Uniform(0.005, 2.5));
    // Every other ray aimed at a box of the row.
    const Eigen::Vector3d target = shapes[static_cast<size_t>(6 + rng.UniformInt(0, 599))].world_from_local.translation;
    const Ray ray = k % 2 ? MakeRay(origin, target - origin)
                          : MakeRay(origin, {rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)});
    const int expected = BruteClosest(shapes, all, ray);
    const auto found = bvh.Closest(shapes, ray, 1e-9, 1e9);
    ASSERT_TRUE(found.has_value());  // inside a closed room every ray hits
    EXPECT_EQ(found->shape, expected);
    small += expected >= 6;
  }
  EXPECT_GT(small, 100);
}

}  // namespace
}  // namespace org::sim
