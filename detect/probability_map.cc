#include "detect/probability_map.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "detect/area_opening.h"

namespace org::detect {

std::string MapNormalisationToString(MapNormalisation n) {
  switch (n) {
    case MapNormalisation::kFrameMaximum: return "paper";
    case MapNormalisation::kNone: return "unnormalised";
    case MapNormalisation::kWeightedMean: return "weighted-mean";
    case MapNormalisation::kFlooredMaximum: return "floored-maximum";
  }
  return "?";
}

MapNormalisation MapNormalisationFromString(const std::string& name) {
  for (MapNormalisation n : {MapNormalisation::kFrameMaximum, MapNormalisation::kNone, MapNormalisation::kWeightedMean,
                             MapNormalisation::kFlooredMaximum}) {
    if (name == MapNormalisationToString(n)) return n;
  }
  throw UsageError("unknown map variant '" + name + "' (expected paper, unnormalised, weighted-mean or floored-maximum)");
}

bool MapOverrides::Check(std::string* why) const {
  if (!(min_blob < 0.1)) {
    if (why) *why = "--map-min-blob must be < 0.1 (a share of the image; < 0 = the default)";
    return false;
  }
  if (!plane_sweep.empty() && plane_sweep != "on" && plane_sweep != "off") {
    if (why) *why = "--plane-sweep must be on or off, not '" + plane_sweep + "'";
    return false;
  }
  if (!normalisation.empty()) {
    try {
      MapNormalisationFromString(normalisation);
    } catch (const UsageError& e) {
      if (why) *why = std::string("--map: ") + e.what();
      return false;
    }
  }
  if (!(normalisation_floor < 0 || normalisation_floor > 0)) {
    if (why) *why = "--map-floor must be > 0 (< 0 = the default)";
    return false;
  }
  if (!refine.empty() && refine != "none" && refine != "colour" && refine != "tight-box") {
    if (why) *why = "--map-refine must be none, colour or tight-box, not '" + refine + "'";
    return false;
  }
  return true;
}

void MapOverrides::ApplyTo(MapOptions* map) const {
  if (!refine.empty()) map->refinement.method = MapRefinementFromString(refine);
  if (min_blob >= 0) map->min_blob_share = min_blob;
  if (refine_gamma >= 0) map->refinement.gamma = refine_gamma;
  if (refine_min_weight >= 0) map->refinement.min_weight = refine_min_weight;
  if (refine_smoothing >= 0) map->refinement.smoothing = refine_smoothing;
  if (!plane_sweep.empty()) map->plane_sweep.enabled = plane_sweep == "on";
  if (!normalisation.empty()) map->normalisation = MapNormalisationFromString(normalisation);
  if (normalisation_floor > 0) map->normalisation_floor = static_cast<float>(normalisation_floor);
  if (crowd_limit >= 0) map->crowd_limit = crowd_limit;
}

bool MapOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(nms_iou > 0 && nms_iou <= 1)) return fail("map.nms_iou must be in (0, 1]");
  if (top_boxes < 1) return fail("map.top_boxes must be >= 1");
  if (!(min_score >= 0 && min_score < 1)) return fail("map.min_score must be in [0, 1)");
  if (!(min_blob_share >= 0 && min_blob_share < 0.1)) return fail("map.min_blob_share must be in [0, 0.1)");
  if (!(normalisation_floor > 0)) return fail("map.normalisation_floor must be > 0");
  if (crowd_limit < 0) return fail("map.crowd_limit must be >= 0 (0 = off)");
  if (!(crowd_iou > 0 && crowd_iou < nms_iou)) return fail("map.crowd_iou must be in (0, map.nms_iou)");
  if (!refinement.Check(why)) return false;
  return plane_sweep.Check(why);
}

double BoxIoU(const cv::Rect2f& a, const cv::Rect2f& b) {
  const double inter = (a & b).area();
  const double uni = static_cast<double>(a.area()) + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

std::vector<size_t> SelectMapBoxes(const std::vector<MapBox>& boxes, const MapOptions& options) {
  std::vector<size_t> order;
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (boxes[i].score > options.min_score && boxes[i].box.area() > 0) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return boxes[a].score > boxes[b].score; });
  std::vector<size_t> kept;
  for (size_t i : order) {
    if (static_cast<int>(kept.size()) >= options.top_boxes) break;
    bool suppressed = false;
    int crowd = 0;
    for (size_t k : kept) {
      const double iou = BoxIoU(cv::Rect2f(boxes[i].box), cv::Rect2f(boxes[k].box));
      if (iou > options.nms_iou) {
        suppressed = true;
        break;
      }
      if (iou > options.crowd_iou) ++crowd;
    }
    if (options.crowd_limit > 0 && crowd >= options.crowd_limit) suppressed = true;
    if (!suppressed) kept.push_back(i);
  }
  return kept;
}

cv::Mat WeightDecayedMap(const std::vector<MapBox>& kept, cv::Size size, MapNormalisation normalisation,
                         const std::vector<cv::Mat>* weights, float floor) {
  ORG_CHECK(floor > 0) << "the floored maximum's floor must be > 0";
  ORG_CHECK(weights == nullptr || weights->size() == kept.size()) << "one weight image per map box";
  cv::Mat map(size, CV_32F, cv::Scalar(0));
  cv::Mat rank(size, CV_32S, cv::Scalar(0));
  for (size_t i = 0; i < kept.size(); ++i) {
    ORG_CHECK(i == 0 || kept[i - 1].score >= kept[i].score) << "map boxes must come in decreasing score";
    const cv::Rect r = kept[i].box & cv::Rect(0, 0, size.width, size.height);
    const cv::Mat* w = weights ? &(*weights)[i] : nullptr;
    ORG_CHECK(w == nullptr || r.area() == 0 || (w->size() == r.size() && w->type() == CV_32F))
        << "map box " << i << ": weights must be CV_32F of the clipped box's size";
    for (int y = r.y; y < r.y + r.height; ++y) {
      float* m = map.ptr<float>(y);
      int* k = rank.ptr<int>(y);
      const float* wy = w ? w->ptr<float>(y - r.y) : nullptr;  // the clipped box's row
      for (int x = r.x; x < r.x + r.width; ++x) {
        ++k[x];
        m[x] += kept[i].score * (wy ? wy[x - r.x] : 1.0f) / static_cast<float>(k[x]);
      }
    }
  }
  switch (normalisation) {
    case MapNormalisation::kFrameMaximum: {
      double max_value = 0;
      cv::minMaxLoc(map, nullptr, &max_value);
      if (max_value > 0) map *= 1.0 / max_value;
      break;
    }
    case MapNormalisation::kFlooredMaximum: {
      double max_value = 0;
      cv::minMaxLoc(map, nullptr, &max_value);
      map *= 1.0 / std::max(max_value, static_cast<double>(floor));
      break;
    }
    case MapNormalisation::kNone:
      cv::min(map, 1.0, map);
      break;
    case MapNormalisation::kWeightedMean: {
      // sum_{k=1..n} 1/k for the n boxes covering each pixel.
      std::vector<float> harmonic(kept.size() + 1, 0.0f);
      for (size_t n = 1; n < harmonic.size(); ++n) harmonic[n] = harmonic[n - 1] + 1.0f / static_cast<float>(n);
      for (int y = 0; y < size.height; ++y) {
        float* m = map.ptr<float>(y);
        const int* k = rank.ptr<int>(y);
        for (int x = 0; x < size.width; ++x) {
          if (k[x] > 0) m[x] = std::min(1.0f, m[x] / harmonic[k[x]]);
        }
      }
      break;
    }
  }
  return map;
}

cv::Mat ObstacleMap(const std::vector<MapBox>& kept, cv::Size size, const MapOptions& options,
                    const std::vector<cv::Mat>* weights) {
  cv::Mat map = WeightDecayedMap(kept, size, options.normalisation, weights, options.normalisation_floor);
  if (options.min_blob_share <= 0) return map;
  map = AreaOpening(map, static_cast<int>(std::lround(options.min_blob_share * static_cast<double>(map.total()))));
  if (options.normalisation == MapNormalisation::kFrameMaximum) {
    double max_value = 0;
    cv::minMaxLoc(map, nullptr, &max_value);
    if (max_value > 0) map *= 1.0 / max_value;
  }
  return map;
}

}  // namespace org::detect
