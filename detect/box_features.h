#pragma once

// The 24 features of a box proposal: the paper's 19 (its Table 1 and
// appendix D, in the order the authors' code computes them, reference_notes
// item 6), 4 of where the box stands on the floor (floor_position.h) and
// the height above the floor that the box's parallax gives (parallax.h).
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
//      centre, clipped to the image, minus the box; 0 when the ring is
//      empty, as the authors' code, whose 0/0 = NaN becomes 0)
//  17  homography error (mean |a - g| over the edge points in the box, px)
//  18  deviation angle (mean gamma asin((a_y - g_y) / |a - g|), radians)
//  19..22  floor distance, bearing, metric width and height of the box's
//      bottom centre through the ground plane (floor_position.h)
//  23  parallax height: c r / (1 + r) for the box's parallax ratio r (m; >0
//      above the floor, <0 below it; 0 without parallax; parallax.h). Unlike
//      17, it does not grow with the baseline, the depth or the resolution.
//
// AR uses every feature but the parallax ones 17, 18, 23; AGR all 24. Features 4, 6..9 (the box's
// position and size as shares of the image) are a prior of the rig the model
// was trained on: where its camera sees the floor, and how large an obstacle
// looks in its field of view. `org train` leaves them out by default in
// favour of 19..22 (TrainOptions; issue 15 note, session 8).
//
// How a box is computed (per frame O(W H), per box O(h log + edge pixels
// inside), about 35 MB of buffers leased from a pool and reused from frame
// to frame, so a stream of frames maps no fresh pages):
//  - edge cues 0..3 from the edge pixels (ucm > 0) grouped by row
//    (RowBuckets): the box's rows are visited, one binary search each; the
//    edge map is thin, so this is a few hundred pixels per box;
//  - colour moments 11..13 from double integral images of H, S, V and their
//    squares (cv::integral);
//  - histograms 14..16 from integral images of the 48 bin indicators in
//    uint16 arithmetic modulo 2^16, exact for any rectangle of fewer than
//    2^16 pixels; larger rectangles are summed as horizontal strips below
//    that size.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/row_buckets.h"

namespace org::detect {

inline constexpr int kNumBoxFeatures = 24;
inline constexpr int kNumPaperFeatures = 19;       // 0..18, the paper's
inline constexpr int kFeatureCentreX = 6;
inline constexpr int kFeatureCentreY = 7;
// area, centre_x, centre_y, width, height (not the aspect ratio).
inline constexpr std::array<int, 5> kRigDependentFeatures = {4, 6, 7, 8, 9};
inline constexpr int kFeatureHomographyError = 17;
inline constexpr int kFeatureDeviationAngle = 18;
inline constexpr int kFirstFloorPositionFeature = 19;  // 19..22
inline constexpr int kLastFloorPositionFeature = 22;
inline constexpr int kFeatureParallaxHeight = 23;
// The features computed through the calibrated ground plane: the floor
// position 19..22 and the parallax height 23 (the camera's height c).
inline constexpr int kFirstGroundFeature = kFirstFloorPositionFeature;
inline constexpr int kLastGroundFeature = kFeatureParallaxHeight;
inline constexpr int kColourHistogramBins = 16;

using BoxFeatureVector = std::array<float, kNumBoxFeatures>;

// Short names, for importance tables and JSON ("max_edge", ..., "metric_height").
const std::array<std::string, kNumBoxFeatures>& BoxFeatureNames();
// The names of `indices` (each in [0, kNumBoxFeatures)), comma-separated.
std::string BoxFeatureNamesOf(const std::vector<int>& indices);

// Precomputed per-frame structures of one frame (working resolution).
// Appearance() is const and thread safe.
class BoxFeatureExtractor {
 public:
  // `bgr`: 8-bit 3-channel; `ucm`: CV_32F in [0, 1], same size.
  BoxFeatureExtractor(const cv::Mat& bgr, const cv::Mat& ucm);

  // Features 0..16 of `box` (working pixels; clipped to the image). The
  // geometry features 17, 18, 23 and the floor position 19..22 are set to 0;
  // the caller fills them in.
  BoxFeatureVector Appearance(const cv::Rect& box, float objectness) const;

  cv::Size size() const { return size_; }

 private:
  struct Buffers;  // pooled scratch images (box_features.cc)
  struct EdgePixel {
    float value;
    int8_t level;  // ucm level bin, -1 when ucm <= 0.01
  };
  struct EdgeStats {
    float max = 0;
    double sum = 0, centre_sum = 0;
    int levels[10] = {};
  };
  void CollectEdgePixels(const cv::Mat& ucm);  // fills edges_
  EdgeStats EdgeStatsOf(const cv::Rect& box, const cv::Rect& centre) const;
  static double Sum(const cv::Mat& integral, const cv::Rect& r);
  // Counts of the 3 x 16 colour bins in r, added to `out`.
  void HistogramOf(const cv::Rect& r, double* out) const;

  cv::Size size_;
  std::shared_ptr<Buffers> buffers_;  // leased from the pool, returned by the destructor
  RowBuckets<EdgePixel> edges_;       // pixels with ucm > 0
};

// Pixel rectangle covered by a float box (rounded, clipped to `size`; may be empty).
cv::Rect ToPixelRect(const cv::Rect2f& box, cv::Size size);

}  // namespace org::detect
