#pragma once

// Stage 9a (not in the paper, optional): the map refined to an obstacle's
// pixels inside each kept box. A box that fits an obstacle also holds floor
// (a stool, a mop or a cable fills a quarter of its box), and the paper's map
// paints the whole box, so the FPR-2% threshold pays for floor pixels around
// every found obstacle and the blob spills onto the floor.
//
// Each kept box b paints a per-pixel weight w_b(p) in [w_min, 1] instead of 1
// (probability_map.h, WeightDecayedMap). The weight contrasts the colours
// inside b with those of its surround R(b) = (b grown by `surround_scale` in
// each dimension, about its centre) \ b, which on a floor is mostly floor:
//   H_b, H_R      colour histograms (BGR, `bins` levels per channel), each
//                 normalised to sum 1;
//   P(p)          = H_b(c(p)) / (H_b(c(p)) + H_R(c(p)))   (object likelihood
//                   of p's colour c(p), as in colour-based tracking; a colour
//                   only inside: 1; a floor colour with share phi of the box:
//                   phi / (phi + 1) <= 0.5);
//   w_b(p)        = max(w_min, (G_sigma * P^gamma)(p)),
// smoothed by a Gaussian G of sigma = `smoothing` x the box's shorter side
// (at least 1 px): per-pixel colour bins are noisy, and a speckled map falls
// apart into many small blobs at the threshold, each a false instance.
// One box paints one object (`single_region`): of the 8-connected regions
// of smoothed P >= 2/3 (colours at least twice as common inside as around),
// only the one with the largest sum of w keeps its weights, the others get
// w_min. Otherwise an obstacle's mirror image, of the obstacle's own colours
// and apart from it by the darker contact line, comes out as an instance of
// its own in every box that holds both.
// `kTightBox` keeps boxes: b paints 1 on the bounding box of its object
// pixels (smoothed P >= 2/3: colours at least twice as common inside as
// around; the
// central `tight_share` of them in x and in y, so stray pixels do not
// stretch it) and w_min on the rest of b, so a box that spills onto the
// floor around an obstacle shrinks to it, and the map cannot fall apart
// into speckles. A box without object pixels keeps weight 1.
// A box whose surround is empty (the box is the image) keeps weight 1. The
// floor homography would add a second cue (pixels whose appearance it
// explains lie on the floor), but at a 5 cm baseline the parallax of an
// obstacle's interior is a fraction of a pixel, so colour is what is used.

#include <string>

#include <opencv2/core.hpp>

namespace org::detect {

enum class MapRefinement { kNone, kColour, kTightBox };
std::string MapRefinementToString(MapRefinement r);            // "none", "colour", "tight-box"
MapRefinement MapRefinementFromString(const std::string& name);  // throws UsageError

struct MapRefinementOptions {
  // Colour by default; kNone is the paper's whole boxes. On a validation
  // render (issue 15 note, session 7) with the mined model, the colour map,
  // one region per box and the map's area opening (probability_map.h) find
  // 66.9% of the obstacles at FPR 2% with 0.98 false blobs per frame; the
  // paper's map 51.8% and 0.95 (colour alone: 67.1% and 1.51).
  MapRefinement method = MapRefinement::kColour;
  int bins = 8;                 // colour levels per channel (8^3 histogram bins)
  double surround_scale = 1.6;  // surround: the box grown to this size, minus the box
  double gamma = 2.0;           // w = P^gamma
  double min_weight = 0.3;      // w_min: lower finds more and splits false boxes into more blobs
  double smoothing = 0.06;      // Gaussian sigma as a share of the box's shorter side (0 = none)
  bool single_region = true;    // kColour: only the box's strongest object region keeps its weights
  double tight_share = 0.96;    // kTightBox: central share of the object pixels the tight box spans
  bool Check(std::string* why) const;
};

// Colour contrast of boxes against their surround in one image.
class BoxColourContrast {
 public:
  // `bgr`: the working image (CV_8UC3) the boxes are in.
  BoxColourContrast(const cv::Mat& bgr, const MapRefinementOptions& options);
  // w_b for the pixels of `box` (clipped to the image): CV_32F of the
  // clipped box's size.
  cv::Mat Weights(const cv::Rect& box) const;

 private:
  // kTightBox's weights from the smoothed likelihood P^gamma of a box.
  cv::Mat TightBoxWeights(const cv::Mat& likelihood, double object_level) const;
  MapRefinementOptions options_;
  cv::Mat bins_;  // CV_16U: the colour bin of every pixel
};

}  // namespace org::detect
