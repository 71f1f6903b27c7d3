#pragma once

// A bounding volume hierarchy over the scene's shapes, for closest-hit and
// any-hit (shadow) queries.
//
// Built top-down: the shapes' boxes are split at the median of their centres
// along the longest axis of the centres' extent until a leaf holds at most
// kLeafSize shapes. Nodes are stored flat, a node's left child right after
// it; traversal keeps a small stack and visits the nearer child first. Ray
// vs. box is the slab test with the precomputed inverse direction.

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
  static constexpr int kLeafSize = 2;

  void Build(const std::vector<Shape>& shapes);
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
  int BuildRange(std::vector<Aabb>& boxes, int begin, int end);

  std::vector<Node> nodes_;
  std::vector<int> order_;
};

}  // namespace org::sim
