#include "detect/map_refinement.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace org::detect {

std::string MapRefinementToString(MapRefinement r) {
  switch (r) {
    case MapRefinement::kNone: return "none";
    case MapRefinement::kColour: return "colour";
    case MapRefinement::kTightBox: return "tight-box";
  }
  return "?";
}

MapRefinement MapRefinementFromString(const std::string& name) {
  for (MapRefinement r : {MapRefinement::kNone, MapRefinement::kColour, MapRefinement::kTightBox}) {
    if (name == MapRefinementToString(r)) return r;
  }
  throw UsageError("unknown map refinement '" + name + "' (expected none, colour or tight-box)");
}

bool MapRefinementOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (bins < 2 || bins > 32) return fail("map refinement: bins must be in [2, 32]");
  if (!(surround_scale > 1 && surround_scale <= 4)) return fail("map refinement: surround_scale must be in (1, 4]");
  if (!(gamma > 0 && gamma <= 8)) return fail("map refinement: gamma must be in (0, 8]");
  if (!(min_weight >= 0 && min_weight <= 1)) return fail("map refinement: min_weight must be in [0, 1]");
  if (!(smoothing >= 0 && smoothing <= 1)) return fail("map refinement: smoothing must be in [0, 1]");
  if (!(tight_share > 0 && tight_share <= 1)) return fail("map refinement: tight_share must be in (0, 1]");
  return true;
}

namespace {

// [first, last] of the central `share` of a histogram's mass.
std::pair<int, int> CentralRange(const std::vector<double>& counts, double share) {
  double total = 0;
  for (double c : counts) total += c;
  const double cut = total * (1 - share) / 2;
  int first = 0, last = static_cast<int>(counts.size()) - 1;
  for (double acc = 0; first < last && acc + counts[first] <= cut; ++first) acc += counts[first];
  for (double acc = 0; last > first && acc + counts[last] <= cut; --last) acc += counts[last];
  return {first, last};
}

// One box paints one object: of the regions where the (smoothed) weight is
// at least `level` (8-connected), only the one with the largest total
// weight keeps its weights; the others drop to 0 (then w_min). Without this
// an obstacle's mirror image, of the obstacle's own colours and separated
// from it by the darker contact line, comes out as an instance of its own.
void KeepStrongestRegion(double level, cv::Mat* weights) {
  cv::Mat labels;
  const int n = cv::connectedComponents(*weights >= level, labels, 8, CV_32S);
  std::vector<double> mass(n, 0.0);
  for (int y = 0; y < weights->rows; ++y) {
    const float* w = weights->ptr<float>(y);
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < weights->cols; ++x) mass[l[x]] += l[x] > 0 ? w[x] : 0.0;
  }
  int keep = n > 1 ? 1 : 0;  // 0: no region
  for (int i = 2; i < n; ++i) keep = mass[i] > mass[keep] ? i : keep;
  weights->setTo(0.0f, (labels != keep) & (labels != 0));
}

}  // namespace

cv::Mat BoxColourContrast::TightBoxWeights(const cv::Mat& likelihood, double object_level) const {
  std::vector<double> columns(likelihood.cols, 0.0), rows(likelihood.rows, 0.0);
  double count = 0;
  for (int y = 0; y < likelihood.rows; ++y) {
    const float* w = likelihood.ptr<float>(y);
    for (int x = 0; x < likelihood.cols; ++x) {
      if (w[x] < object_level) continue;
      columns[x] += 1;
      rows[y] += 1;
      count += 1;
    }
  }
  cv::Mat weights(likelihood.size(), CV_32F, cv::Scalar(1.0f));
  if (count == 0) return weights;  // nothing stands out: the whole box
  const auto [x0, x1] = CentralRange(columns, options_.tight_share);
  const auto [y0, y1] = CentralRange(rows, options_.tight_share);
  weights.setTo(cv::Scalar(options_.min_weight));
  weights(cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1)).setTo(cv::Scalar(1.0f));
  return weights;
}

BoxColourContrast::BoxColourContrast(const cv::Mat& bgr, const MapRefinementOptions& options) : options_(options) {
  ORG_CHECK(!bgr.empty() && bgr.type() == CV_8UC3) << "map refinement needs an 8-bit BGR image";
  std::string why;
  if (!options_.Check(&why)) throw UsageError(why);
  bins_.create(bgr.size(), CV_16U);
  const int n = options_.bins;
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* p = bgr.ptr<cv::Vec3b>(y);
    uint16_t* b = bins_.ptr<uint16_t>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int c0 = p[x][0] * n / 256, c1 = p[x][1] * n / 256, c2 = p[x][2] * n / 256;
      b[x] = static_cast<uint16_t>((c0 * n + c1) * n + c2);
    }
  }
}

cv::Mat BoxColourContrast::Weights(const cv::Rect& box_in) const {
  const cv::Rect image(0, 0, bins_.cols, bins_.rows);
  const cv::Rect box = box_in & image;
  if (box.area() <= 0) return cv::Mat();
  const double gw = box.width * (options_.surround_scale - 1) / 2, gh = box.height * (options_.surround_scale - 1) / 2;
  const int grow_x = std::max(1, static_cast<int>(std::lround(gw))), grow_y = std::max(1, static_cast<int>(std::lround(gh)));
  const cv::Rect grown = cv::Rect(box.x - grow_x, box.y - grow_y, box.width + 2 * grow_x, box.height + 2 * grow_y) & image;

  const size_t num_bins = static_cast<size_t>(options_.bins) * options_.bins * options_.bins;
  std::vector<double> inside(num_bins, 0.0), surround(num_bins, 0.0);
  double surround_count = 0;
  for (int y = grown.y; y < grown.y + grown.height; ++y) {
    const uint16_t* b = bins_.ptr<uint16_t>(y);
    const bool row_in_box = y >= box.y && y < box.y + box.height;
    for (int x = grown.x; x < grown.x + grown.width; ++x) {
      if (row_in_box && x >= box.x && x < box.x + box.width) {
        inside[b[x]] += 1;
      } else {
        surround[b[x]] += 1;
        surround_count += 1;
      }
    }
  }
  cv::Mat weights(box.size(), CV_32F, cv::Scalar(1.0f));
  if (surround_count == 0) return weights;  // no surround to contrast with
  const double inside_count = box.area();
  // Weight per bin (only bins present inside matter).
  std::vector<float> bin_weight(num_bins, 1.0f);
  for (size_t c = 0; c < num_bins; ++c) {
    if (inside[c] == 0) continue;
    const double h_in = inside[c] / inside_count, h_r = surround[c] / surround_count;
    const double p = h_in / (h_in + h_r);
    bin_weight[c] = static_cast<float>(std::pow(p, options_.gamma));
  }
  for (int y = 0; y < box.height; ++y) {
    const uint16_t* b = bins_.ptr<uint16_t>(box.y + y) + box.x;
    float* w = weights.ptr<float>(y);
    for (int x = 0; x < box.width; ++x) w[x] = bin_weight[b[x]];
  }
  if (options_.smoothing > 0) {
    const double sigma = std::max(1.0, options_.smoothing * std::min(box.width, box.height));
    cv::GaussianBlur(weights, weights, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  }
  if (options_.method == MapRefinement::kTightBox) return TightBoxWeights(weights, std::pow(2.0 / 3.0, options_.gamma));
  if (options_.single_region) KeepStrongestRegion(std::pow(2.0 / 3.0, options_.gamma), &weights);
  cv::max(weights, options_.min_weight, weights);
  return weights;
}

}  // namespace org::detect
