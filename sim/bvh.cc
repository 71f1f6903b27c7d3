#include "sim/bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace org::sim {

namespace {

double HalfArea(const Aabb& box) {
  const Eigen::Vector3d e = (box.max - box.min).cwiseMax(0.0);
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

// The best SAH split of order[begin, end): axis and count on the left
// (0 when no split beats a leaf of all of them).
struct Split {
  int axis = 0;
  int left_count = 0;
  double cost = std::numeric_limits<double>::infinity();
};

// By box centre along the axis (index on ties, so the tree is deterministic).
void SortAlong(std::vector<int>& order, const std::vector<Aabb>& boxes, int begin, int end, int axis) {
  std::sort(order.begin() + begin, order.begin() + end, [&](int a, int b) {
    const double ca = boxes[a].min[axis] + boxes[a].max[axis], cb = boxes[b].min[axis] + boxes[b].max[axis];
    return ca < cb || (ca == cb && a < b);
  });
}

Split BestSplit(std::vector<int>& order, const std::vector<Aabb>& boxes, int begin, int end, double area) {
  Split best;
  const int n = end - begin;
  std::vector<double> right_area(static_cast<size_t>(n));
  for (int axis = 0; axis < 3; ++axis) {
    SortAlong(order, boxes, begin, end, axis);
    Aabb right;
    for (int i = n - 1; i >= 1; --i) {
      right.Extend(boxes[order[begin + i]]);
      right_area[static_cast<size_t>(i)] = HalfArea(right);
    }
    Aabb left;
    for (int i = 1; i < n; ++i) {
      left.Extend(boxes[order[begin + i - 1]]);
      const double cost =
          Bvh::kTraversalCost + (HalfArea(left) * i + right_area[static_cast<size_t>(i)] * (n - i)) / area;
      if (cost < best.cost) best = Split{axis, i, cost};
    }
  }
  return best;
}

}  // namespace

void Bvh::Build(const std::vector<Shape>& shapes) {
  std::vector<int> all(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) all[i] = static_cast<int>(i);
  Build(shapes, all);
}

void Bvh::Build(const std::vector<Shape>& shapes, const std::vector<int>& subset) {
  nodes_.clear();
  order_ = subset;
  std::vector<Aabb> boxes(shapes.size());
  for (int i : subset) {
    ORG_CHECK(i >= 0 && i < static_cast<int>(shapes.size())) << "shape " << i << " of " << shapes.size();
    boxes[static_cast<size_t>(i)] = shapes[static_cast<size_t>(i)].Bounds();
  }
  if (!order_.empty()) BuildRange(boxes, 0, static_cast<int>(order_.size()), 0);
}

int Bvh::BuildRange(const std::vector<Aabb>& boxes, int begin, int end, int depth) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(Node());
  Aabb bounds;
  for (int i = begin; i < end; ++i) bounds.Extend(boxes[order_[i]]);
  nodes_[index].box = bounds;
  const int n = end - begin;
  const double area = HalfArea(bounds);
  Split split;
  if (n > 1 && area > 0 && depth < kMaxSahDepth) split = BestSplit(order_, boxes, begin, end, area);
  // A degenerate box or a deep branch: halve (keeps the depth, and so the
  // traversal stack, logarithmic from here on).
  if (n > 1 && !(area > 0 && depth < kMaxSahDepth)) split = Split{0, n / 2, 0.0};
  if (n <= kLeafSize && !(split.cost < n)) {
    nodes_[index].first = begin;
    nodes_[index].count = n;
    return index;
  }
  SortAlong(order_, boxes, begin, end, split.axis);
  const int mid = begin + split.left_count;
  BuildRange(boxes, begin, mid, depth + 1);
  const int right = BuildRange(boxes, mid, end, depth + 1);
  nodes_[index].right = right;
  return index;
}

namespace {
// Entry distance of the ray into the box, or +inf when missed within (t_min, t_max).
inline double SlabEntry(const Aabb& box, const Eigen::Vector3d& o, const Eigen::Vector3d& inv, double t_min,
                        double t_max) {
  double t0 = t_min, t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    double ta = (box.min[i] - o[i]) * inv[i];
    double tb = (box.max[i] - o[i]) * inv[i];
    if (ta > tb) std::swap(ta, tb);
    // NaN (0 * inf) compares false and leaves the interval as is.
    if (ta > t0) t0 = ta;
    if (tb < t1) t1 = tb;
    if (t0 > t1) return INFINITY;
  }
  return t0;
}

// The stack holds at most one pending sibling per level.
static_assert(Bvh::kMaxSahDepth + 32 < 64, "traversal stack too small for the tree depth");

struct StackEntry {
  int node;
  double t;  // where the ray enters the node's box
};
}  // namespace

std::optional<BvhHit> Bvh::Closest(const std::vector<Shape>& shapes, const Ray& ray, double t_min,
                                   double t_max) const {
  if (nodes_.empty()) return std::nullopt;
  const Eigen::Vector3d inv = ray.direction.cwiseInverse();
  std::optional<BvhHit> best;
  double best_t = t_max;
  StackEntry stack[64];
  int top = 0;
  const double t_root = SlabEntry(nodes_[0].box, ray.origin, inv, t_min, best_t);
  if (t_root == INFINITY) return std::nullopt;
  stack[top++] = StackEntry{0, t_root};
  while (top > 0) {
    const StackEntry entry = stack[--top];
    if (entry.t > best_t) continue;  // a closer hit was found after it was pushed
    const Node& node = nodes_[entry.node];
    if (node.count > 0) {
      for (int k = 0; k < node.count; ++k) {
        const int s = order_[node.first + k];
        if (auto hit = IntersectShape(shapes[s], ray, t_min, best_t)) {
          best_t = hit->t;
          best = BvhHit{*hit, s};
        }
      }
      continue;
    }
    const int left = entry.node + 1;
    const double tl = SlabEntry(nodes_[left].box, ray.origin, inv, t_min, best_t);
    const double tr = SlabEntry(nodes_[node.right].box, ray.origin, inv, t_min, best_t);
    // Push the farther child first so the nearer one is visited first.
    if (tl <= tr) {
      if (tr != INFINITY) stack[top++] = StackEntry{node.right, tr};
      if (tl != INFINITY) stack[top++] = StackEntry{left, tl};
    } else {
      if (tl != INFINITY) stack[top++] = StackEntry{left, tl};
      if (tr != INFINITY) stack[top++] = StackEntry{node.right, tr};
    }
  }
  return best;
}

bool Bvh::Any(const std::vector<Shape>& shapes, const Ray& ray, double t_min, double t_max) const {
  if (nodes_.empty()) return false;
  const Eigen::Vector3d inv = ray.direction.cwiseInverse();
  if (SlabEntry(nodes_[0].box, ray.origin, inv, t_min, t_max) == INFINITY) return false;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int index = stack[--top];
    const Node& node = nodes_[index];
    if (node.count > 0) {
      for (int k = 0; k < node.count; ++k) {
        if (IntersectShape(shapes[order_[node.first + k]], ray, t_min, t_max)) return true;
      }
      continue;
    }
    if (SlabEntry(nodes_[node.right].box, ray.origin, inv, t_min, t_max) != INFINITY) stack[top++] = node.right;
    if (SlabEntry(nodes_[index + 1].box, ray.origin, inv, t_min, t_max) != INFINITY) stack[top++] = index + 1;
  }
  return false;
}

}  // namespace org::sim
