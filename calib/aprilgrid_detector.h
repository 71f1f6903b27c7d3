#pragma once

// Detection of Kalibr AprilGrids (capture/dataset/calibration_target.h) with
// libapriltag 3, adapted to Kalibr's 2-bit black tag border.
//
// libapriltag decodes a quad by mapping it to [-1, 1]^2 = width_at_border
// bits (the quad is the outer edge of the black border), sampling the
// border's black ring at bit 0.5 and width_at_border - 0.5 and the white
// ring just outside, then the data bits at (bit_x + 0.5) / width_at_border.
// Stock tag36h11 has width_at_border = 8 (6 data bits + 1-bit border); a
// Kalibr tag is 10 bits across (2-bit border), so the adapted family is a
// copy of tag36h11 with width_at_border = 10, total_width = 12 and every
// bit position shifted by one bit inwards. Codes and their bit order are
// unchanged, so ids are the standard tag36h11 ids.
//
// Per detected tag: ids outside the grid, duplicated ids, tags with a
// Hamming distance above max_hamming and tags with a corner closer than
// border_margin_px to the image border are dropped. Each tag corner (an X
// junction between the tag and a corner square) is refined with
// cv::cornerSubPix in a window scaled to the tag's size in the image; a
// corner the refinement moves farther than its window is dropped, and one
// that disagrees with its neighbours is refined again or dropped (options).

#include <string>

#include <opencv2/core.hpp>

#include "calib/corner_observations.h"
#include "capture/dataset/calibration_target.h"

namespace org::calib {

struct AprilgridDetectorOptions {
  // libapriltag quad detection on an image decimated by this factor (1 = full
  // resolution; corners are refined at full resolution in any case).
  double quad_decimate = 1.0;
  // Gaussian blur sigma before quad detection (0 = none).
  double quad_sigma = 0.0;
  // Largest accepted number of corrected bits.
  int max_hamming = 1;
  // Smallest accepted libapriltag decision margin.
  double min_decision_margin = 20.0;
  // Tags with a corner closer to the image border than this are dropped (px).
  double border_margin_px = 4.0;
  // Sub-pixel refinement on/off, and the largest half window (px).
  bool subpixel = true;
  int max_subpixel_half_window = 8;
  // Quads are detected on the image with black regions thinned by one pixel
  // (3x3 grey dilation): at the AprilGrid's tag corners the corner squares
  // touch the tags diagonally, and a single dark pixel there joins them into
  // one black component, which libapriltag's 4-connected segmentation can
  // no longer fit as quads. Corners are then refined on the original image.
  // Quads are detected on both images; a tag found on the original keeps
  // that quad (thinning erodes the bits of small tags).
  bool separate_corner_squares = true;
  // Each refined corner is checked against a homography of its 8 nearest
  // neighbours on the target; one off by more than max(1, half window / 4)
  // px is refined again from that prediction, and dropped if still off.
  bool check_neighbours = true;
  // libapriltag worker threads.
  int num_threads = 1;

  bool Check(std::string* why) const;
};

struct AprilgridDetection {
  TargetView view;            // corners, ids = Kalibr point indices
  int num_tags = 0;           // accepted tags
  int num_rejected_tags = 0;  // decoded but dropped (border, id, duplicate)
  int num_out_of_grid = 0;    // decoded tag36h11 ids beyond the target's tags
  int max_id_seen = -1;       // largest decoded id (a wrong tagRows/tagCols shows here)
};

// Holds the libapriltag detector and the adapted family; reuse it across
// images. Not thread safe (one detector per thread).
class AprilgridDetector {
 public:
  AprilgridDetector(const CalibrationTarget& target, const AprilgridDetectorOptions& options = {});
  ~AprilgridDetector();
  AprilgridDetector(const AprilgridDetector&) = delete;
  AprilgridDetector& operator=(const AprilgridDetector&) = delete;

  // `image`: 8-bit gray or BGR. The view's name is set to `name`.
  AprilgridDetection Detect(const cv::Mat& image, const std::string& name = "") const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace org::calib
