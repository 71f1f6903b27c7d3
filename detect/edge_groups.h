#pragma once

// Edge groups for the EdgeBoxes scorer (Zitnick and Dollar 2014, section 3.1).
//
// Edge pixels (strength > edge_min_mag, not on the image border) are grouped
// greedily: from an unassigned pixel, a group grows by repeatedly taking, of
// all unassigned 8-neighbours of its pixels, the one whose orientation differs
// least from the pixel that found it, while the summed orientation change
// (in units of pi, each at most 1/2) stays below edge_merge_thr. Groups whose
// summed magnitude is at most cluster_min_mag are dissolved and their pixels
// given to the adjacent group of most similar orientation. Each group i has
// a magnitude m_i (sum of strengths), a mean position x_i, a mean orientation
// theta_i (mean of the doubled angle) and a representative pixel (the group
// pixel nearest x_i) that decides whether the group is inside a box. Groups
// closer than 2 pixels get the affinity
//   a(i, j) = |cos(theta_i - theta_ij) cos(theta_j - theta_ij)|^gamma,
// theta_ij the normal of the line through x_i and x_j: 1 when both groups
// lie along one smooth contour, 0 when they meet at a right angle.

#include <vector>

#include <opencv2/core.hpp>

#include "detect/edge_map.h"

namespace org::detect {

struct EdgeGroupOptions {
  float edge_min_mag = 0.1f;
  float edge_merge_thr = 0.5f;
  float cluster_min_mag = 0.5f;
  float gamma = 2.f;
  int affinity_radius = 2;
};

struct EdgeGroups {
  cv::Mat ids;                    // CV_32S: group id 1..count(), 0 none
  std::vector<float> magnitude;   // by id (index 0 unused)
  std::vector<float> mean_x, mean_y, mean_orientation;
  std::vector<int> rep_x, rep_y;  // representative pixel
  // Affinities in compressed rows: neighbours of i are
  // neighbour[offset[i] .. offset[i + 1]), with affinity[] alongside.
  std::vector<int> offset;
  std::vector<int> neighbour;
  std::vector<float> affinity;
  int count() const { return static_cast<int>(magnitude.size()) - 1; }
};

EdgeGroups GroupEdges(const EdgeMap& edges, const EdgeGroupOptions& options);

}  // namespace org::detect
