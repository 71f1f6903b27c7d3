#include "detect/structured_edge_features.h"

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/structured_edge_detection.hpp>

#include "core/error.h"

namespace org::detect {

bool StructuredEdgeOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (shrink < 1 || shrink > 4) out << "shrink must be 1..4, got " << shrink << "; ";
  if (patch_size < 8 || patch_size > 64 || patch_size % (2 * shrink) != 0) {
    out << "patch_size must be 8..64 and a multiple of 2 shrink, got " << patch_size << "; ";
  }
  if (inner_size < 2 || inner_size > patch_size || (patch_size - inner_size) % 2 != 0) {
    out << "inner_size must be 2..patch_size with an even difference, got " << inner_size << "; ";
  }
  if (orientations < 1 || orientations > 8) out << "orientations must be 1..8, got " << orientations << "; ";
  for (int r : {gradient_smoothing_radius, regular_smoothing_radius, self_similarity_smoothing_radius,
                gradient_normalization_radius}) {
    if (r < 0 || r > 16) out << "smoothing radii must be 0..16, got " << r << "; ";
  }
  if (grid_size < 2 || grid_size > FeatureSide()) out << "grid_size must be 2..patch/shrink, got " << grid_size << "; ";
  if (stride < shrink || stride % shrink != 0) out << "stride must be a multiple of shrink, got " << stride << "; ";
  if (trees < 1 || trees > 64) out << "trees must be 1..64, got " << trees << "; ";
  if (trees_to_evaluate < 1 || trees_to_evaluate > trees) {
    out << "trees_to_evaluate must be 1..trees, got " << trees_to_evaluate << "; ";
  }
  if (why) *why = out.str();
  return out.str().empty();
}

cv::Mat ToForestInput(const cv::Mat& bgr) {
  ORG_CHECK(bgr.type() == CV_8UC3) << "structured edges need an 8-bit BGR image";
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32F, 1.0 / 255.0);
  return rgb;
}

EdgeChannels ComputeEdgeChannels(const cv::Mat& rgb, const StructuredEdgeOptions& options) {
  ORG_CHECK(rgb.type() == CV_32FC3) << "structured edge channels need CV_32FC3 RGB in [0, 1]";
  const int pad = options.Padding();
  cv::Mat padded;
  cv::copyMakeBorder(rgb, padded, pad, pad, pad, pad, cv::BORDER_REFLECT);
  cv::Mat features;
  cv::ximgproc::createRFFeatureGetter()->getFeatures(padded, features, options.gradient_normalization_radius,
                                                      options.gradient_smoothing_radius, options.shrink,
                                                      options.Channels(), options.orientations);
  EdgeChannels channels;
  const float shrink = static_cast<float>(options.shrink);
  channels.regular = TriangleSmooth(features, cvRound(options.regular_smoothing_radius / shrink));
  channels.self_similarity = TriangleSmooth(features, cvRound(options.self_similarity_smoothing_radius / shrink));
  if (channels.regular.data == features.data) channels.regular = features.clone();
  if (channels.self_similarity.data == features.data) channels.self_similarity = features.clone();
  return channels;
}

PatchFeatureIndex::PatchFeatureIndex(const StructuredEdgeOptions& options, int channel_image_cols)
    : cols_(channel_image_cols), channels_(options.Channels()), num_regular_(options.NumRegularFeatures()) {
  const int s = options.FeatureSide();
  regular_.resize(num_regular_);
  for (int id = 0; id < num_regular_; ++id) {
    const int z = id / (s * s), col = (id % (s * s)) / s, row = (id % (s * s)) % s;
    regular_[id] = (row * cols_ + col) * channels_ + z;
  }
  const int g = options.grid_size, cells = g * g;
  const int h = cvRound(s / (2.0 * g));
  std::vector<int> pos(g);
  for (int i = 0; i < g; ++i) pos[i] = static_cast<int>((i + 1) * (s + 2 * h - 1) / (g + 1.0) - h + 0.5f);
  pair_a_.reserve(options.NumSelfSimilarityFeatures());
  pair_b_.reserve(options.NumSelfSimilarityFeatures());
  for (int z = 0; z < channels_; ++z) {
    for (int a = 0; a < cells; ++a) {
      for (int b = a + 1; b < cells; ++b) {
        pair_a_.push_back((pos[a % g] * cols_ + pos[a / g]) * channels_ + z);
        pair_b_.push_back((pos[b % g] * cols_ + pos[b / g]) * channels_ + z);
      }
    }
  }
}

}  // namespace org::detect
