#include "detect/structured_edge_features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <opencv2/core/utility.hpp>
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

namespace {

// CIE Luv of linear-ish RGB in [0, 1], scaled as Dollar's toolbox (and
// OpenCV's feature getter) do: L / 270 from a 1024-entry table of
// 116 y^(1/3) - 16, u and v shifted by 88 / 270 and 134 / 270.
cv::Mat RgbToLuv(const cv::Mat& rgb) {
  const float a = 29.f * 29.f * 29.f / 27.f, y0 = 8.f / a, maxi = 1.f / 270.f;
  const float minu = -88.f * maxi, minv = -134.f * maxi, un = 0.197833f, vn = 0.468331f;
  std::array<float, 1064> table;
  for (int i = 0; i < 1024; ++i) {
    const float y = i / 1024.f;
    table[i] = (y > y0 ? 116.f * std::pow(y, 1.f / 3.f) - 16.f : y * a) * maxi;
  }
  for (int i = 1024; i < 1064; ++i) table[i] = table[1023];
  cv::Mat luv(rgb.size(), CV_32FC3);
  cv::parallel_for_(cv::Range(0, rgb.rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      const float* in = rgb.ptr<float>(r);
      float* out = luv.ptr<float>(r);
      for (int c = 0; c < rgb.cols * 3; c += 3) {
        const float R = in[c], G = in[c + 1], B = in[c + 2];
        const float x = 0.430574f * R + 0.341550f * G + 0.178325f * B;
        const float y = 0.222015f * R + 0.706655f * G + 0.071330f * B;
        const float z = 0.020183f * R + 0.129553f * G + 0.939180f * B;
        const float nz = static_cast<float>(1.0 / static_cast<double>(x + 15 * y + 3 * z + 1e-35));
        const float l = out[c] = table[std::clamp(cvFloor(1024 * y), 0, 1063)];
        out[c + 1] = l * (13 * 4 * x * nz - 13 * un) - minu;
        out[c + 2] = l * (13 * 9 * y * nz - 13 * vn) - minv;
      }
    }
  });
  return luv;
}

// Normalised gradient magnitude M / (tri(M, r) + 0.01) of the strongest
// channel, and its histogram over `bins` orientations in [0, pi) summed over
// cell x cell blocks (each pixel adds M / cell^2 to the bin round(o bins / pi)).
void GradientHistogram(const cv::Mat& image, int bins, int cell, int normalization_radius, cv::Mat* magnitude,
                       cv::Mat* histogram) {
  // Central differences f(x + 1) - f(x - 1), the border reflected (f(-1) =
  // f(0)): OpenCV's Sobel of aperture 1, fused into the per-pixel loop.
  const int channels = image.channels(), cols = image.cols, rows = image.rows;
  magnitude->create(image.size(), CV_32F);
  cv::Mat bin(image.size(), CV_8U);
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int r = range.start; r < range.end; ++r) {
      const float* row = image.ptr<float>(r);
      const float* up = image.ptr<float>(std::max(r - 1, 0));
      const float* down = image.ptr<float>(std::min(r + 1, rows - 1));
      float* m = magnitude->ptr<float>(r);
      uint8_t* b = bin.ptr<uint8_t>(r);
      for (int c = 0; c < cols; ++c) {
        const float* left = row + std::max(c - 1, 0) * channels;
        const float* right = row + std::min(c + 1, cols - 1) * channels;
        float best = -1e-5f, gx = 0, gy = 0;
        for (int k = 0; k < channels; ++k) {
          const float vx = right[k] - left[k], vy = down[c * channels + k] - up[c * channels + k];
          const float m2 = vx * vx + vy * vy;
          if (m2 > best) best = m2, gx = vx, gy = vy;
        }
        m[c] = std::sqrt(best);
        float angle = cv::fastAtan2(gy, gx) / 180.f - 1.f * (gy < 0);
        if (std::fabs(gx) + std::fabs(gy) < 1e-5f) angle = 0.5f;
        const int o = cvRound(angle * bins);
        b[c] = static_cast<uint8_t>(o >= bins ? 0 : o);
      }
    }
  });
  cv::Mat norm = TriangleSmooth(*magnitude, normalization_radius);
  norm += 0.01;
  cv::divide(*magnitude, norm, *magnitude);
  histogram->create((image.rows + cell - 1) / cell, (image.cols + cell - 1) / cell, CV_32FC(bins));
  histogram->setTo(0);
  const float weight = 1.f / (cell * cell);
  for (int r = 0; r < image.rows; ++r) {
    const float* m = magnitude->ptr<float>(r);
    const uint8_t* b = bin.ptr<uint8_t>(r);
    float* h = histogram->ptr<float>(r / cell);
    for (int c = 0; c < image.cols; ++c) h[(c / cell) * bins + b[c]] += m[c] * weight;
  }
}

cv::Mat Resized(const cv::Mat& src, cv::Size size) {
  if (size == src.size()) return src;
  cv::Mat dst;
  cv::resize(src, dst, size, 0, 0, size.width < src.cols && size.height < src.rows ? cv::INTER_AREA : cv::INTER_LINEAR);
  return dst;
}

// The 13 channels of a padded image: Luv, then per scale (1, 1/2) magnitude
// and histogram, on the shrunk grid (what OpenCV's RFFeatureGetter computes).
cv::Mat ChannelImage(const cv::Mat& padded, const StructuredEdgeOptions& o) {
  const cv::Mat luv = RgbToLuv(padded);
  const cv::Size shrunk(cvRound(padded.cols / static_cast<float>(o.shrink)), cvRound(padded.rows / static_cast<float>(o.shrink)));
  std::vector<cv::Mat> parts;
  cv::split(Resized(luv, shrunk), parts);
  for (const float scale : {1.f, 0.5f}) {
    const int cell = std::max(1, static_cast<int>(o.shrink * scale));
    const cv::Size scaled(cvRound(padded.cols * scale), cvRound(padded.rows * scale));
    cv::Mat magnitude, histogram;
    GradientHistogram(TriangleSmooth(Resized(luv, scaled), o.gradient_smoothing_radius), o.orientations, cell,
                      o.gradient_normalization_radius, &magnitude, &histogram);
    parts.push_back(Resized(magnitude, shrunk));
    std::vector<cv::Mat> bins;
    cv::split(Resized(histogram, shrunk), bins);
    parts.insert(parts.end(), bins.begin(), bins.end());
  }
  cv::Mat features;
  cv::merge(parts, features);
  return features;
}

}  // namespace

EdgeChannels ComputeEdgeChannels(const cv::Mat& rgb, const StructuredEdgeOptions& options, bool opencv_reference) {
  ORG_CHECK(rgb.type() == CV_32FC3) << "structured edge channels need CV_32FC3 RGB in [0, 1]";
  const int pad = options.Padding();
  cv::Mat padded;
  cv::copyMakeBorder(rgb, padded, pad, pad, pad, pad, cv::BORDER_REFLECT);
  cv::Mat features;
  if (opencv_reference) {
    cv::ximgproc::createRFFeatureGetter()->getFeatures(padded, features, options.gradient_normalization_radius,
                                                        options.gradient_smoothing_radius, options.shrink,
                                                        options.Channels(), options.orientations);
  } else {
    features = ChannelImage(padded, options);
  }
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
