#pragma once

// The patch features of a structured edge forest (Dollar and Zitnick,
// "Structured Forests for Fast Edge Detection", ICCV 2013), exactly as
// OpenCV's cv::ximgproc::StructuredEdgeDetection computes them at
// inference, so that a forest trained here runs there too (and in
// StructuredEdgeForest::PredictDense, the project's own reader).
//
// Channels, on the image padded by (patch - inner) / 2 (reflected) and
// shrunk by `shrink`: CIE Luv (3), then at the full and half scale the
// normalised gradient magnitude M / (tri(M, r_norm) + 0.01) and its
// magnitude-weighted histogram over `orientations` directions: 3 + 2 (1 + o)
// channels (13 for o = 4). OpenCV's RFFeatureGetter computes them. Two
// smoothed copies: "regular" (triangle filter of radius
// round(r_reg / shrink)) and "self-similarity" (round(r_ss / shrink)).
//
// A patch is the (patch / shrink)^2 grid of channel pixels whose top-left is
// at shrunk (row, col); its inner_size^2 output pixels start at (row, col) *
// shrink in the unpadded image. Feature ids (MATLAB's column-major order):
//   id < R = c s^2 (s = patch / shrink): channel id / s^2, column
//      (id % s^2) / s, row (id % s^2) % s of the regular channels;
//   id >= R: the difference of two cells of a g x g grid of the
//      self-similarity channels, over every cell pair a < b of every channel
//      (c g^2 (g^2 - 1) / 2 of them), cell a at row pos[a % g], column
//      pos[a / g], pos[i] = int((i + 1)(s + 2h - 1) / (g + 1) - h + 0.5),
//      h = round(s / 2g).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/triangle_filter.h"

namespace org::detect {

// What a structured edge model is made of (the keys of OpenCV's model file,
// "options"); the defaults are Dollar and Zitnick's, with fewer trees.
struct StructuredEdgeOptions {
  int patch_size = 32;                        // imWidth: side of the feature patch (px)
  int inner_size = 16;                        // gtWidth: side of the predicted label patch (px)
  int shrink = 2;                             // channel downsampling
  int orientations = 4;                       // gradient orientations per scale
  int gradient_smoothing_radius = 0;          // triangle radius before the gradients
  int regular_smoothing_radius = 2;           // of the regular channels (px of the image)
  int self_similarity_smoothing_radius = 8;   // of the self-similarity channels
  int gradient_normalization_radius = 4;      // of the magnitude normalisation
  int grid_size = 5;                          // self-similarity cells per side
  int stride = 2;                             // between evaluated patches (px)
  int trees = 8;                              // trees in the model
  int trees_to_evaluate = 4;                  // trees evaluated per patch (inference)

  int Channels() const { return 3 + 2 * (orientations + 1); }
  int FeatureSide() const { return patch_size / shrink; }
  int Padding() const { return (patch_size - inner_size) / 2; }
  int NumRegularFeatures() const { return Channels() * FeatureSide() * FeatureSide(); }
  int NumSelfSimilarityFeatures() const {
    return Channels() * grid_size * grid_size * (grid_size * grid_size - 1) / 2;
  }
  int NumFeatures() const { return NumRegularFeatures() + NumSelfSimilarityFeatures(); }
  bool Check(std::string* why) const;
};

// The two smoothed channel images of one image (CV_32FC(Channels()), on the
// padded and shrunk grid).
struct EdgeChannels {
  cv::Mat regular;
  cv::Mat self_similarity;
};

// `rgb`: CV_32FC3, RGB in [0, 1] (OpenCV's detectEdges input). The
// project's implementation by default (the same formulas, parallel, a few
// times faster); `opencv_reference`: OpenCV's RFFeatureGetter itself (what
// OpenCV's detectEdges uses; the tests compare the two).
EdgeChannels ComputeEdgeChannels(const cv::Mat& rgb, const StructuredEdgeOptions& options,
                                 bool opencv_reference = false);

// 8-bit BGR (the project's images) to the forest's input.
cv::Mat ToForestInput(const cv::Mat& bgr);

// Feature id -> element offsets into an EdgeChannels image of a given width,
// relative to the patch's top-left channel pixel.
class PatchFeatureIndex {
 public:
  PatchFeatureIndex(const StructuredEdgeOptions& options, int channel_image_cols);

  // Value of feature `id` of the patch whose top-left channel pixel is
  // (row, col); the caller keeps the patch inside the image.
  float Value(const EdgeChannels& channels, int row, int col, int id) const {
    const size_t base = (static_cast<size_t>(row) * cols_ + col) * channels_;
    if (id < num_regular_) return channels.regular.ptr<float>()[base + regular_[id]];
    const int n = id - num_regular_;
    const float* ss = channels.self_similarity.ptr<float>() + base;
    return ss[pair_a_[n]] - ss[pair_b_[n]];
  }
  // The same with row pointers of both images at the patch's top-left (fast path).
  float Value(const float* regular, const float* self_similarity, int id) const {
    if (id < num_regular_) return regular[regular_[id]];
    const int n = id - num_regular_;
    return self_similarity[pair_a_[n]] - self_similarity[pair_b_[n]];
  }

 private:
  int cols_ = 0, channels_ = 0, num_regular_ = 0;
  std::vector<int> regular_, pair_a_, pair_b_;
};

}  // namespace org::detect
