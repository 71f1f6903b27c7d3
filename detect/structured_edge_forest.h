#pragma once

// A structured edge forest (Dollar and Zitnick, ICCV 2013 / PAMI 2015): the
// model that the learned edges of the detector's first stage run
// (EdgeMethod::kStructuredForest), its file and its inference.
//
// Each tree maps a patch's features (structured_edge_features.h) through
// binary splits `feature < threshold` (left) to a leaf that holds a
// segmentation of the inner patch, stored as its boundary pixels. Inference
// (PredictDense): at every stride-th location, trees_to_evaluate of the
// trees (tree ((i + j) mod 2T' + k) mod T for location (i, j), k < T') vote
// 2 stride^2 / (inner^2 T') on each boundary pixel of their leaf; the votes
// are summed and smoothed by a triangle of radius 1. The result is the
// dense edge probability E (about [0, 1]); the detector thins it by
// non-maximum suppression.
//
// File: OpenCV's FileStorage model format (`.yml`, or `.yml.gz` compressed),
// the one cv::ximgproc::createStructuredEdgeDetection reads:
//   options: {stride, shrinkNumber, patchSize, patchInnerSize,
//             numberOfGradientOrientations, gradientSmoothingRadius,
//             regFeatureSmoothingRadius, ssFeatureSmoothingRadius,
//             gradientNormalizationRadius, selfsimilarityGridSize,
//             numberOfTrees, numberOfTreesToEvaluate}
//   childs, featureIds, thresholds: per tree a list of N entries (every tree
//     padded to the same N with unreachable leaves); childs[k] = 0 for a
//     leaf, else c with the children at c - 1 (< threshold) and c (0-based,
//     within the tree);
//   edgeBoundaries: one list of T N + 1 offsets into edgeBins, node n of
//     tree t at t N + n; edgeBins: the boundary pixels of the leaves, as
//     column * inner + row of the inner patch.
// OpenCV's implementation is therefore a second reader of the files written
// here; tests compare the two.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/structured_edge_features.h"

namespace org::detect {

struct StructuredEdgeTree {
  // Per node: child = 0 for a leaf, else the index of the left child (the
  // right one follows it).
  std::vector<int> child;
  std::vector<int> feature;
  std::vector<float> threshold;
  // Per node (empty for inner nodes): boundary pixels of the leaf's inner
  // patch, column * inner_size + row.
  std::vector<std::vector<uint16_t>> boundary;

  size_t size() const { return child.size(); }
  // Index of the leaf that a patch reaches; `value(id)` gives its features.
  template <typename FeatureFn>
  int Leaf(FeatureFn&& value) const {
    int node = 0;
    while (child[node] != 0) node = value(feature[node]) < threshold[node] ? child[node] : child[node] + 1;
    return node;
  }
};

// Training record of a model (not in OpenCV's reader; kept in the file).
struct StructuredEdgeModelInfo {
  std::string created;       // ISO 8601 UTC
  std::string roots;         // training roots, ';'-separated
  size_t frames = 0;         // training frames
  size_t samples_per_tree = 0;
  uint64_t seed = 0;
  std::string boundary_truth;  // "object ids" or "labels"
};

class StructuredEdgeForest {
 public:
  StructuredEdgeOptions options;
  std::vector<StructuredEdgeTree> trees;
  StructuredEdgeModelInfo info;

  // Checks options and trees (indices, features, bins in range); throws org::Error.
  void Validate(const std::string& context) const;
  // Writes the OpenCV-format model atomically (`.gz` suffix: compressed).
  void Save(const std::filesystem::path& path) const;
  // Reads a model (ours or any OpenCV-format one); throws org::FormatError
  // naming the file and key.
  static StructuredEdgeForest Load(const std::filesystem::path& path);

  // Dense edge probabilities (CV_32F, the image's size) of `rgb` (CV_32FC3
  // RGB in [0, 1], ToForestInput), as OpenCV's detectEdges computes them
  // (with `opencv_channels`, from OpenCV's own channel features: equal to
  // detectEdges' output to float rounding).
  cv::Mat PredictDense(const cv::Mat& rgb, bool opencv_channels = false) const;

  size_t TotalNodes() const;
  size_t TotalLeaves() const;
};

}  // namespace org::detect
