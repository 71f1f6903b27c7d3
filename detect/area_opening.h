#pragma once

// Stage 9b (not in the paper, optional): the map's grey-level area opening,
// which removes every blob smaller than `min_area` pixels at every threshold
// at once.
//
// The evaluation (and the detector's mask) thresholds the map at many levels
// t; each 8-connected blob of {p : M(p) > t} smaller than a handful of
// pixels is noise (a false instance per frame it appears in), but a pixel
// rule cannot remove it at one level without changing the others. The area
// opening gamma_A (Vincent 1993; the union-find form of Meijster and
// Wilkinson 2002) is the largest map below M whose every level set has only
// components of at least A pixels:
//   {gamma_A(M) >= t} = union of the components of {M >= t} with >= A px,
// for every t. So a speck is lowered to the level of what surrounds it, a
// peak narrower than A atop a larger blob is flattened to the blob, and
// every blob of at least A pixels keeps its values. It is computed once per
// map: pixels in decreasing value (a counting sort on 16-bit levels) join
// the 8-neighbour components already seen, a component merging while it is
// smaller than A; a second pass gives every pixel the value of its first
// ancestor that was at least A pixels when it closed. O(N alpha(N)).

#include <opencv2/core.hpp>

namespace org::detect {

// gamma_A(map) for a CV_32F map with values in [0, 1] (quantised to 1/65535
// for the ordering; the output values are the input's). min_area <= 1
// returns a copy.
cv::Mat AreaOpening(const cv::Mat& map, int min_area);

}  // namespace org::detect
