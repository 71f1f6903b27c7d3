#include "sim/bvh.h"

#include <algorithm>
#include <cmath>

namespace org::sim {

void Bvh::Build(const std::vector<Shape>& shapes) {
  nodes_.clear();
  order_.resize(shapes.size());
  std::vector<Aabb> boxes(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) {
    order_[i] = static_cast<int>(i);
    boxes[i] = shapes[i].Bounds();
  }
  if (!shapes.empty()) BuildRange(boxes, 0, static_cast<int>(shapes.size()));
}

int Bvh::BuildRange(std::vector<Aabb>& boxes, int begin, int end) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(Node());
  Aabb bounds, centres;
  for (int i = begin; i < end; ++i) {
    bounds.Extend(boxes[order_[i]]);
    centres.Extend(boxes[order_[i]].Centre());
  }
  nodes_[index].box = bounds;
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  int axis = 0;
  const Eigen::Vector3d extent = centres.max - centres.min;
  if (extent.y() > extent[axis]) axis = 1;
  if (extent.z() > extent[axis]) axis = 2;
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
    const double ca = boxes[a].Centre()[axis], cb = boxes[b].Centre()[axis];
    return ca < cb || (ca == cb && a < b);
  });
  BuildRange(boxes, begin, mid);
  const int right = BuildRange(boxes, mid, end);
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
}  // namespace

std::optional<BvhHit> Bvh::Closest(const std::vector<Shape>& shapes, const Ray& ray, double t_min,
                                   double t_max) const {
  if (nodes_.empty()) return std::nullopt;
  const Eigen::Vector3d inv = ray.direction.cwiseInverse();
  std::optional<BvhHit> best;
  double best_t = t_max;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (SlabEntry(node.box, ray.origin, inv, t_min, best_t) == INFINITY) continue;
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
    const int left = static_cast<int>(&node - nodes_.data()) + 1;
    const double tl = SlabEntry(nodes_[left].box, ray.origin, inv, t_min, best_t);
    const double tr = SlabEntry(nodes_[node.right].box, ray.origin, inv, t_min, best_t);
    // Push the farther child first so the nearer one is visited first.
    if (tl <= tr) {
      if (tr != INFINITY) stack[top++] = node.right;
      if (tl != INFINITY) stack[top++] = left;
    } else {
      if (tl != INFINITY) stack[top++] = left;
      if (tr != INFINITY) stack[top++] = node.right;
    }
  }
  return best;
}

bool Bvh::Any(const std::vector<Shape>& shapes, const Ray& ray, double t_min, double t_max) const {
  if (nodes_.empty()) return false;
  const Eigen::Vector3d inv = ray.direction.cwiseInverse();
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (SlabEntry(node.box, ray.origin, inv, t_min, t_max) == INFINITY) continue;
    if (node.count > 0) {
      for (int k = 0; k < node.count; ++k) {
        if (IntersectShape(shapes[order_[node.first + k]], ray, t_min, t_max)) return true;
      }
      continue;
    }
    stack[top++] = node.right;
    stack[top++] = static_cast<int>(&node - nodes_.data()) + 1;
  }
  return false;
}

}  // namespace org::sim
