#include "detect/edge_groups.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace org::detect {
namespace {

constexpr float kPi = static_cast<float>(CV_PI);

// Orientation difference in units of pi, in [0, 1/2].
inline float OrientationGap(float a, float b) {
  float v = std::fabs(a - b) / kPi;
  return v > 0.5f ? 1.f - v : v;
}

struct Candidate {
  float gap;
  int x, y;
};

// Greedy growth of groups from every unassigned edge pixel (ids: -1 none, 0 unassigned).
int GrowGroups(const cv::Mat& orientation, float merge_thr, cv::Mat* ids) {
  const int rows = ids->rows, cols = ids->cols;
  cv::Mat seen(ids->size(), CV_32S, cv::Scalar(0));  // group that put the pixel on its frontier
  std::vector<Candidate> frontier;
  int next = 1;
  for (int y = 1; y < rows - 1; ++y) {
    for (int x = 1; x < cols - 1; ++x) {
      if (ids->at<int>(y, x) != 0) continue;
      const int id = next++;
      frontier.clear();
      int cx = x, cy = y;
      float total = 0.f;
      while (true) {
        ids->at<int>(cy, cx) = id;
        seen.at<int>(cy, cx) = id;
        const float o0 = orientation.at<float>(cy, cx);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = cx + dx, ny = cy + dy;
            if (ids->at<int>(ny, nx) != 0 || seen.at<int>(ny, nx) == id) continue;
            seen.at<int>(ny, nx) = id;
            frontier.push_back({OrientationGap(orientation.at<float>(ny, nx), o0), nx, ny});
          }
        }
        if (frontier.empty()) break;
        size_t best = 0;
        for (size_t i = 1; i < frontier.size(); ++i) {
          if (frontier[i].gap < frontier[best].gap) best = i;
        }
        total += frontier[best].gap;
        if (total >= merge_thr) break;
        cx = frontier[best].x;
        cy = frontier[best].y;
        frontier[best] = frontier.back();
        frontier.pop_back();
      }
    }
  }
  return next - 1;
}

// Dissolves weak groups; their pixels join the neighbouring group of most similar orientation.
void DissolveWeakGroups(const cv::Mat& strength, const cv::Mat& orientation, float min_mag, int count,
                        cv::Mat* ids) {
  std::vector<double> mag(count + 1, 0.0);
  for (int y = 0; y < ids->rows; ++y) {
    const int* row = ids->ptr<int>(y);
    const float* s = strength.ptr<float>(y);
    for (int x = 0; x < ids->cols; ++x) {
      if (row[x] > 0) mag[row[x]] += s[x];
    }
  }
  for (int y = 0; y < ids->rows; ++y) {
    int* row = ids->ptr<int>(y);
    for (int x = 0; x < ids->cols; ++x) {
      if (row[x] > 0 && mag[row[x]] <= min_mag) row[x] = 0;
    }
  }
  bool changed = true;
  while (changed) {
    changed = false;
    for (int y = 1; y < ids->rows - 1; ++y) {
      for (int x = 1; x < ids->cols - 1; ++x) {
        if (ids->at<int>(y, x) != 0) continue;
        const float o0 = orientation.at<float>(y, x);
        float best_gap = 10.f;
        int best = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int j = ids->at<int>(y + dy, x + dx);
            if (j <= 0) continue;
            const float gap = OrientationGap(orientation.at<float>(y + dy, x + dx), o0);
            if (gap < best_gap) {
              best_gap = gap;
              best = j;
            }
          }
        }
        if (best > 0) {
          ids->at<int>(y, x) = best;
          changed = true;
        }
      }
    }
  }
  // Pixels that found no group are no edges.
  ids->forEach<int>([](int& id, const int*) {
    if (id < 0) id = 0;
  });
}

}  // namespace

EdgeGroups GroupEdges(const EdgeMap& edges, const EdgeGroupOptions& options) {
  const cv::Mat& strength = edges.strength;
  const cv::Mat& orientation = edges.orientation;
  ORG_CHECK(strength.type() == CV_32FC1 && orientation.type() == CV_32FC1) << "edge map must be CV_32F";
  ORG_CHECK(strength.size() == orientation.size()) << "edge strength and orientation sizes differ";
  const int rows = strength.rows, cols = strength.cols;
  EdgeGroups groups;
  groups.ids.create(rows, cols, CV_32S);
  for (int y = 0; y < rows; ++y) {
    const float* s = strength.ptr<float>(y);
    int* id = groups.ids.ptr<int>(y);
    for (int x = 0; x < cols; ++x) {
      const bool border = x == 0 || y == 0 || x == cols - 1 || y == rows - 1;
      id[x] = (border || s[x] <= options.edge_min_mag) ? -1 : 0;
    }
  }
  if (rows < 3 || cols < 3) {
    groups.ids.setTo(0);
    groups.magnitude.assign(1, 0.f);
    groups.offset.assign(2, 0);
    return groups;
  }
  const int grown = GrowGroups(orientation, options.edge_merge_thr, &groups.ids);
  DissolveWeakGroups(strength, orientation, options.cluster_min_mag, grown, &groups.ids);

  // Compact ids in order of first appearance (raster order).
  std::vector<int> remap(grown + 1, 0);
  int n = 0;
  for (int y = 0; y < rows; ++y) {
    int* id = groups.ids.ptr<int>(y);
    for (int x = 0; x < cols; ++x) {
      if (id[x] <= 0) continue;
      if (remap[id[x]] == 0) remap[id[x]] = ++n;
      id[x] = remap[id[x]];
    }
  }
  std::vector<double> mag(n + 1, 0.0), sx(n + 1, 0.0), sy(n + 1, 0.0), ox(n + 1, 0.0), oy(n + 1, 0.0);
  for (int y = 0; y < rows; ++y) {
    const int* id = groups.ids.ptr<int>(y);
    const float* s = strength.ptr<float>(y);
    const float* o = orientation.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const int j = id[x];
      if (j <= 0) continue;
      const double m = s[x];
      mag[j] += m;
      sx[j] += m * x;
      sy[j] += m * y;
      ox[j] += m * std::cos(2.0 * o[x]);
      oy[j] += m * std::sin(2.0 * o[x]);
    }
  }
  groups.magnitude.assign(n + 1, 0.f);
  groups.mean_x.assign(n + 1, 0.f);
  groups.mean_y.assign(n + 1, 0.f);
  groups.mean_orientation.assign(n + 1, 0.f);
  for (int j = 1; j <= n; ++j) {
    groups.magnitude[j] = static_cast<float>(mag[j]);
    groups.mean_x[j] = static_cast<float>(sx[j] / mag[j]);
    groups.mean_y[j] = static_cast<float>(sy[j] / mag[j]);
    groups.mean_orientation[j] = static_cast<float>(std::atan2(oy[j], ox[j]) / 2.0);
  }
  // Representative pixel: the group's pixel nearest its mean position.
  groups.rep_x.assign(n + 1, 0);
  groups.rep_y.assign(n + 1, 0);
  std::vector<float> best(n + 1, 1e30f);
  for (int y = 0; y < rows; ++y) {
    const int* id = groups.ids.ptr<int>(y);
    for (int x = 0; x < cols; ++x) {
      const int j = id[x];
      if (j <= 0) continue;
      const float dx = x - groups.mean_x[j], dy = y - groups.mean_y[j];
      const float d = dx * dx + dy * dy;
      if (d < best[j]) {
        best[j] = d;
        groups.rep_x[j] = x;
        groups.rep_y[j] = y;
      }
    }
  }
  // Neighbouring pairs within the radius.
  std::vector<std::pair<int, int>> pairs;
  const int r = options.affinity_radius;
  for (int y = r; y < rows - r; ++y) {
    const int* id = groups.ids.ptr<int>(y);
    for (int x = r; x < cols - r; ++x) {
      const int s0 = id[x];
      if (s0 <= 0) continue;
      for (int dy = -r; dy <= r; ++dy) {
        const int* nrow = groups.ids.ptr<int>(y + dy);
        for (int dx = -r; dx <= r; ++dx) {
          const int s1 = nrow[x + dx];
          if (s1 > s0) pairs.emplace_back(s0, s1);
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  std::vector<int> degree(n + 2, 0);
  for (const auto& [a, b] : pairs) {
    ++degree[a];
    ++degree[b];
  }
  groups.offset.assign(n + 2, 0);
  for (int j = 1; j <= n + 1; ++j) groups.offset[j] = groups.offset[j - 1] + degree[j - 1];
  groups.neighbour.assign(groups.offset[n + 1], 0);
  groups.affinity.assign(groups.offset[n + 1], 0.f);
  std::vector<int> fill(groups.offset.begin(), groups.offset.end() - 1);
  for (const auto& [a, b] : pairs) {
    const float theta = std::atan2(groups.mean_y[a] - groups.mean_y[b], groups.mean_x[a] - groups.mean_x[b]) + kPi / 2;
    const float c = std::fabs(std::cos(groups.mean_orientation[a] - theta) *
                              std::cos(groups.mean_orientation[b] - theta));
    const float aff = std::pow(c, options.gamma);
    groups.neighbour[fill[a]] = b;
    groups.affinity[fill[a]++] = aff;
    groups.neighbour[fill[b]] = a;
    groups.affinity[fill[b]++] = aff;
  }
  return groups;
}

}  // namespace org::detect
