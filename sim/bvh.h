#pragma once

// A bounding volume hierarchy over the scene's shapes, for closest-hit and
// any-hit (shadow) queries.
//
// Built top-down with the surface area heuristic (SAH): for a node with the
// shapes S and box area A, every split of S sorted by box centre along x, y
// and z is scored
//   cost = kTraversalCost + (A_left * |left| + A_right * |right|) / A
// (the expected number of shape tests for a ray that enters the node, as a
// ray enters a child box with probability about A_child / A); the node stays
// a leaf when no split beats |S| and |S| <= kLeafSize. Below depth
// kMaxSahDepth nodes are halved, which bounds the depth (and the traversal
// stack) for any input. Nodes are stored flat, a node's left child right
// after it; traversal keeps a stack of (node, entry distance), tests a
// child's box when it is pushed, visits the nearer child first and skips a
// node entered beyond the closest hit so far. Ray vs. box is the slab test
// with the precomputed inverse direction.

#include <optional>
#include <vector>

#include "sim/shapes.h"

namespace org::sim {

struct BvhHit {
  ShapeHit hit;
  int shape = -1;
};

class Bvh {
 public:
  static constexpr int kLeafSize = 4;             // most shapes in a leaf
  static constexpr double kTraversalCost = 0.5;  // one box test, in shape tests
  static constexpr int kMaxSahDepth = 24;        // deeper nodes split at the median

  void Build(const std::vector<Shape>& shapes);
  // Over the shapes[i] for i in `subset` only (queries still take the whole
  // vector; hits report indices into it).
  void Build(const std::vector<Shape>& shapes, const std::vector<int>& subset);
  // Closest hit with t in (t_min, t_max) over `shapes` (the vector given to Build).
  std::optional<BvhHit> Closest(const std::vector<Shape>& shapes, const Ray& ray, double t_min,
                                double t_max) const;
  // True when any shape is hit with t in (t_min, t_max).
  bool Any(const std::vector<Shape>& shapes, const Ray& ray, double t_min, double t_max) const;
  bool empty() const { return nodes_.empty(); }

 private:
  struct Node {
    Aabb box;
    int right = -1;  // index of the right child; left child is this + 1
    int first = 0;   // leaf: first entry in order_
    int count = 0;   // leaf: number of shapes (0 for inner nodes)
  };
  int BuildRange(const std::vector<Aabb>& boxes, int begin, int end, int depth);

  std::vector<Node> nodes_;
  std::vector<int> order_;
};

}  // namespace org::sim
