#include "detect/box_relocalisation.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>
#include <utility>

namespace org::detect {
namespace {

struct RectHash {
  size_t operator()(const cv::Rect& r) const {
    size_t h = static_cast<size_t>(r.x);
    for (int v : {r.y, r.width, r.height}) h = h * 1000003u ^ static_cast<size_t>(v);
    return h;
  }
};

}  // namespace

bool RelocalisationOptions::Check(std::string* why) const {
  if (count < 0) {
    *why = "relocalisation count must be >= 0 (0 = off), got " + std::to_string(count);
    return false;
  }
  if (trim_count < 0) {
    *why = "edge trim count must be >= 0 (0 = off), got " + std::to_string(trim_count);
    return false;
  }
  if (!(trim_threshold > 0.f && trim_threshold < 1.f)) {
    *why = "edge trim threshold must lie in (0, 1), got " + std::to_string(trim_threshold);
    return false;
  }
  if (step_px < 1) {
    *why = "relocalisation step must be >= 1 working px, got " + std::to_string(step_px);
    return false;
  }
  for (const auto& [name, shares] : {std::pair{"bottom", &bottom_shares}, std::pair{"top", &top_shares}}) {
    for (float share : *shares) {
      if (!(share > 0.f && share < 1.f)) {
        *why = std::string("relocalisation ") + name + " shares must lie in (0, 1), got " + std::to_string(share);
        return false;
      }
    }
  }
  if (!(rank_weight > 0.f && rank_weight <= 1.f)) {
    *why = "relocalisation rank weight must be in (0, 1], got " + std::to_string(rank_weight);
    return false;
  }
  return true;
}

std::vector<cv::Rect> SideMoves(const cv::Rect& box, cv::Size image_size, int step) {
  const cv::Rect image(0, 0, image_size.width, image_size.height);
  std::vector<cv::Rect> moves;
  moves.reserve(8);
  for (int d : {-step, step}) {  // -step: the side moves out, +step: in
    const int x0 = box.x, y0 = box.y, x1 = box.x + box.width, y1 = box.y + box.height;
    const cv::Rect candidates[4] = {
        cv::Rect(cv::Point(x0 + d, y0), cv::Point(x1, y1)),  // left side
        cv::Rect(cv::Point(x0, y0 + d), cv::Point(x1, y1)),  // top
        cv::Rect(cv::Point(x0, y0), cv::Point(x1 - d, y1)),  // right
        cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1 - d)),  // bottom
    };
    for (const cv::Rect& c : candidates) {
      const cv::Rect m = c & image;
      if (m.width >= 2 && m.height >= 2 && m != box) moves.push_back(m);
    }
  }
  return moves;
}

std::vector<cv::Rect> ShareMoves(const cv::Rect& box, const std::vector<float>& bottom_shares,
                                 const std::vector<float>& top_shares) {
  std::vector<cv::Rect> moves;
  moves.reserve(bottom_shares.size() + top_shares.size());
  auto add = [&](int top, int bottom) {
    const cv::Rect m(box.x, top, box.width, bottom - top);
    if (m.height >= 2 && m != box) moves.push_back(m);
  };
  const int y0 = box.y, y1 = box.y + box.height;
  for (float share : bottom_shares) add(y0, y1 - static_cast<int>(std::lround(share * box.height)));
  for (float share : top_shares) add(y0 + static_cast<int>(std::lround(share * box.height)), y1);
  return moves;
}

std::optional<cv::Rect> EdgeTrim(const cv::Rect& box, const cv::Mat& edge_integral, float threshold) {
  const cv::Rect image(0, 0, edge_integral.cols - 1, edge_integral.rows - 1);
  const cv::Rect b = box & image;
  if (b.width < 2 || b.height < 2) return std::nullopt;
  auto at = [&](int y, int x) { return edge_integral.at<double>(y, x); };
  const int x0 = b.x, y0 = b.y, x1 = b.x + b.width, y1 = b.y + b.height;
  std::vector<double> rows(b.height), cols(b.width);
  for (int y = y0; y < y1; ++y) rows[y - y0] = at(y + 1, x1) - at(y + 1, x0) - at(y, x1) + at(y, x0);
  for (int x = x0; x < x1; ++x) cols[x - x0] = at(y1, x + 1) - at(y0, x + 1) - at(y1, x) + at(y0, x);
  // [first, last] of the entries of at least `threshold` times the largest.
  auto span = [threshold](const std::vector<double>& mass) {
    const double least = threshold * *std::max_element(mass.begin(), mass.end());
    int first = 0, last = static_cast<int>(mass.size()) - 1;
    while (first < last && mass[first] < least) ++first;
    while (last > first && mass[last] < least) --last;
    return std::pair{first, last};
  };
  const auto [top, bottom] = span(rows);
  const auto [left, right] = span(cols);
  const cv::Rect trim(cv::Point(x0 + left, y0 + top), cv::Point(x0 + right + 1, y0 + bottom + 1));
  if (trim.width < 2 || trim.height < 2 || trim == box) return std::nullopt;
  return trim;
}

std::vector<cv::Rect> RelocalisationCandidates(const std::vector<ScoredBox>& scored, cv::Size image_size,
                                               const RelocalisationOptions& options, std::vector<size_t>* parent,
                                               const cv::Mat* edge_integral) {
  std::unordered_set<cv::Rect, RectHash> seen;
  for (const ScoredBox& b : scored) seen.insert(b.work_box);
  std::vector<cv::Rect> out;
  parent->clear();
  auto add = [&](const cv::Rect& m, size_t i) {
    if (!seen.insert(m).second) return;
    out.push_back(m);
    parent->push_back(i);
  };
  // Calls move(i) for the first `limit` proposals of `scored` that are not
  // the caller's extra boxes or moves themselves.
  auto for_best = [&](int limit, const auto& move) {
    int taken = 0;
    for (size_t i = 0; i < scored.size() && taken < limit; ++i) {
      const ScoredBox& b = scored[i];
      if (b.extra_index >= 0 || b.relocalised || b.work_box.area() <= 0) continue;
      ++taken;
      move(i);
    }
  };
  for_best(options.count, [&](size_t i) {
    const cv::Rect& box = scored[i].work_box;
    for (const cv::Rect& m : SideMoves(box, image_size, options.step_px)) add(m, i);
    for (const cv::Rect& m : ShareMoves(box, options.bottom_shares, options.top_shares)) add(m, i);
  });
  if (edge_integral != nullptr && !edge_integral->empty()) {
    for_best(options.trim_count, [&](size_t i) {
      if (const auto m = EdgeTrim(scored[i].work_box, *edge_integral, options.trim_threshold)) add(*m, i);
    });
  }
  return out;
}

}  // namespace org::detect
