#pragma once

// The 19 features of a box proposal (the paper's Table 1 and appendix D, in
// the order the authors' code computes them, reference_notes item 6).
// W x H is the working image size; (x, y, w, h) the box; ucm the edge map's
// strength in [0, 1]; HSV in [0, 1].
//
//   0  max ucm in the box
//   1  share of the most populated ucm level bin among box pixels with
//      ucm > 0.01 (10 bins, edges 0.01 0.0114 0.0155 0.024 0.043 0.08 0.154
//      0.27 0.38 0.55 1); 0 when no such pixel
//   2  mean ucm over the centre box (w/2 x h/2, same centre)
//   3  mean ucm over the box
//   4  w h / (W H)   5  w / h   6  cx / W   7  cy / H   8  w / W   9  h / H
//  10  objectness (the EdgeBoxes score)
//  11..13  standard deviation of H, S, V in the box
//  14..16  1 - cosine similarity of the box's and the ring's histograms of
//      H, S, V (16 bins each; ring = the box grown to 2w x 2h about its
//      centre, clipped to the image, minus the box; 1 when the ring is empty)
//  17  homography error (mean |a - g| over the edge points in the box, px)
//  18  deviation angle (mean gamma asin((a_y - g_y) / |a - g|), radians)
//
// AR uses features 0..16, AGR all 19. Every region sum comes from an
// integral image, the box maximum from per-column sparse tables, so a box
// costs O(w) and the image O(W H (bins)).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace org::detect {

inline constexpr int kNumBoxFeatures = 19;
inline constexpr int kNumAppearanceFeatures = 17;
inline constexpr int kFeatureHomographyError = 17;
inline constexpr int kFeatureDeviationAngle = 18;
inline constexpr int kColourHistogramBins = 16;

using BoxFeatureVector = std::array<float, kNumBoxFeatures>;

// Short names, for importance tables and JSON ("max_edge", ..., "deviation_angle").
const std::array<std::string, kNumBoxFeatures>& BoxFeatureNames();

// Precomputed integral images of one frame (working resolution).
class BoxFeatureExtractor {
 public:
  // `bgr`: 8-bit 3-channel; `ucm`: CV_32F in [0, 1], same size.
  BoxFeatureExtractor(const cv::Mat& bgr, const cv::Mat& ucm);

  // Features 0..16 of `box` (working pixels; clipped to the image). The
  // geometry features 17, 18 are set to 0; the caller fills them in.
  BoxFeatureVector Appearance(const cv::Rect& box, float objectness) const;

  cv::Size size() const { return size_; }

 private:
  double Sum(const cv::Mat& integral, const cv::Rect& r) const;
  float MaxUcm(const cv::Rect& r) const;

  // Interleaved integral images of bin counts: (H + 1) x (W + 1) x bins.
  struct BinIntegral {
    int bins = 0, stride = 0;
    std::vector<int32_t> data;
    void Build(const cv::Mat& bin_index, int num_bins, int channels_total);
    const int32_t* At(int row, int col) const { return data.data() + (static_cast<size_t>(row) * stride + col) * bins; }
    // Counts of every bin in r (added into `out`, size bins).
    void Sum(const cv::Rect& r, double* out) const;
  };

  cv::Size size_;
  cv::Mat ucm_sum_;                       // CV_64F integral of ucm
  BinIntegral levels_;                    // ucm level bins (10)
  std::array<cv::Mat, 3> hsv_sum_;        // CV_64F integrals of H, S, V
  std::array<cv::Mat, 3> hsv_sqsum_;      // CV_64F integrals of squares
  BinIntegral hist_;                      // 3 channels x 16 bins
  std::vector<cv::Mat> ucm_column_max_;   // sparse tables: level k holds max over rows [r, r + 2^k)
};

// Pixel rectangle covered by a float box (rounded, clipped to `size`; may be empty).
cv::Rect ToPixelRect(const cv::Rect2f& box, cv::Size size);

}  // namespace org::detect
