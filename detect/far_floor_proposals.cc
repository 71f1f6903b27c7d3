#include "detect/far_floor_proposals.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/floor_position.h"

namespace org::detect {

bool FarFloorOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (!(near_distance > 0)) out << "far_floor.near_distance must be > 0 m, got " << near_distance << "; ";
  if (!(far_distance > near_distance)) {
    out << "far_floor.far_distance must be > near_distance (" << near_distance << " m), got " << far_distance << "; ";
  }
  if (!(max_height >= 0)) out << "far_floor.max_height must be >= 0 m, got " << max_height << "; ";
  if (!(scale > 1 && scale <= 4)) out << "far_floor.scale must be in (1, 4], got " << scale << "; ";
  if (context_px < 0) out << "far_floor.context_px must be >= 0, got " << context_px << "; ";
  if (!(min_box_area_1080p >= 1.f)) out << "far_floor.min_box_area_1080p must be >= 1, got " << min_box_area_1080p << "; ";
  if (!(max_box_area_1080p >= min_box_area_1080p)) {
    out << "far_floor.max_box_area_1080p must be >= min_box_area_1080p (" << min_box_area_1080p << "), got "
        << max_box_area_1080p << "; ";
  }
  if (edges != FarFloorEdges::kDetector && edges != FarFloorEdges::kGuided) out << "far_floor.edges is not a FarFloorEdges; ";
  if (!(alpha > 0.f && alpha < 1.f)) out << "far_floor.alpha must be in (0, 1), got " << alpha << "; ";
  if (max_boxes < 1) out << "far_floor.max_boxes must be >= 1, got " << max_boxes << "; ";
  if (mirror_splits < 0) out << "far_floor.mirror_splits must be >= 0, got " << mirror_splits << "; ";
  if (why) *why = out.str();
  return out.str().empty();
}

void FarFloorOverrides::ApplyTo(FarFloorOptions* options) const {
  if (!mode.empty()) {
    if (mode != "on" && mode != "off") throw UsageError("--far-floor must be 'on' or 'off', got '" + mode + "'");
    options->enabled = mode == "on";
  }
  if (!edges.empty()) {
    if (edges != "guided" && edges != "detector") {
      throw UsageError("--far-floor-edges must be 'guided' or 'detector', got '" + edges + "'");
    }
    options->edges = edges == "guided" ? FarFloorEdges::kGuided : FarFloorEdges::kDetector;
  }
  if (scale >= 0) options->scale = scale;
  if (near_distance >= 0) options->near_distance = near_distance;
  if (far_distance >= 0) options->far_distance = far_distance;
  if (max_boxes >= 0) options->max_boxes = max_boxes;
  std::string why;
  if (!options->Check(&why)) throw UsageError("--far-floor-*: " + why);
}

namespace {

// Rows where the floor points at `distance` ahead (raised by `height`)
// appear, across the field of view: the lowest and highest of those inside
// the image's columns; false when none is.
bool RowsAtDistance(const CameraModel& camera, const FloorFrame& floor, cv::Size size, double distance, double height,
                    double* lowest, double* highest) {
  bool any = false;
  constexpr int kSamples = 121;
  for (int i = 0; i < kSamples; ++i) {
    const double lateral = distance * (-4.0 + 8.0 * i / (kSamples - 1));  // up to 76 degrees to each side
    const Eigen::Vector3d p = floor.foot + distance * floor.forward + lateral * floor.right + height * floor.normal;
    if (p.z() <= 1e-3) continue;
    // Outside the view before distortion: skipped (a distortion polynomial
    // can fold such points back into the image).
    const double pinhole_x = camera.fx * p.x() / p.z() + camera.cx;
    if (pinhole_x < -0.25 * size.width || pinhole_x > 1.25 * size.width) continue;
    const Eigen::Vector2d px = camera.Project(p);
    if (!(px.x() >= 0 && px.x() < size.width) || !std::isfinite(px.y())) continue;
    *lowest = any ? std::max(*lowest, px.y()) : px.y();
    *highest = any ? std::min(*highest, px.y()) : px.y();
    any = true;
  }
  return any;
}

}  // namespace

cv::Range FarFloorRows(const CameraModel& camera, const GroundPlane& ground, cv::Size work_size,
                       const FarFloorOptions& options) {
  const std::optional<FloorFrame> floor = FloorFrameOf(ground);
  if (!floor) return cv::Range(0, 0);  // looking straight down: no "ahead"
  double near_low = 0, near_high = 0, far_low = 0, far_high = 0;
  const bool near_seen = RowsAtDistance(camera, *floor, work_size, options.near_distance, 0, &near_low, &near_high);
  const bool far_seen =
      RowsAtDistance(camera, *floor, work_size, options.far_distance, options.max_height, &far_low, &far_high);
  if (!near_seen && !far_seen) return cv::Range(0, 0);
  // A side not seen lies beyond the image (the near floor below it, the far
  // floor above it), as the camera looks down at the floor ahead.
  const double top = far_seen ? far_high : 0.0;
  const double bottom = near_seen ? near_low : static_cast<double>(work_size.height);
  const int start = std::clamp(static_cast<int>(std::floor(top)), 0, work_size.height);
  const int end = std::clamp(static_cast<int>(std::ceil(bottom)) + 1, 0, work_size.height);
  return end > start ? cv::Range(start, end) : cv::Range(0, 0);
}

FarFloorBand CutFarFloorBand(const cv::Mat& full_bgr, cv::Size work_size, cv::Range rows,
                             const FarFloorOptions& options) {
  FarFloorBand band;
  if (rows.empty() || full_bgr.empty()) return band;
  const double full_from_work = static_cast<double>(full_bgr.cols) / work_size.width;
  // The band's width: scale times the working width, at most the input's.
  const int width = std::min(full_bgr.cols, static_cast<int>(std::lround(options.scale * work_size.width)));
  const double band_from_full = static_cast<double>(width) / full_bgr.cols;
  const int context_full = static_cast<int>(std::ceil(options.context_px / band_from_full));
  const int y0 = std::max(0, static_cast<int>(std::floor(rows.start * full_from_work)) - context_full);
  const int y1 = std::min(full_bgr.rows, static_cast<int>(std::ceil(rows.end * full_from_work)) + context_full);
  if (y1 <= y0) return band;
  band.full_rows = cv::Rect(0, y0, full_bgr.cols, y1 - y0);
  band.top_is_border = y0 == 0;
  band.bottom_is_border = y1 == full_bgr.rows;
  const int height = std::max(1, static_cast<int>(std::lround((y1 - y0) * band_from_full)));
  cv::resize(full_bgr(band.full_rows), band.bgr, cv::Size(width, height), 0, 0,
             width < full_bgr.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  band.full_from_band_x = static_cast<double>(full_bgr.cols) / width;
  band.full_from_band_y = static_cast<double>(y1 - y0) / height;
  return band;
}

EdgeMap GuidedFarFloorEdges(const FarFloorBand& band, const EdgeMap& work_edges, double work_from_full,
                            float min_guide) {
  ORG_CHECK(!band.empty()) << "far floor: no band";
  // The working edges' soft strength over the band, resampled onto its
  // grid (bilinear), below min_guide dropped (the floor's faint texture).
  cv::Mat map_x(band.bgr.size(), CV_32F), map_y(band.bgr.size(), CV_32F);
  const double work_per_band_x = band.full_from_band_x * work_from_full;
  for (int r = 0; r < band.bgr.rows; ++r) {
    float* mx = map_x.ptr<float>(r);
    float* my = map_y.ptr<float>(r);
    const float y = static_cast<float>((band.full_rows.y + (r + 0.5) * band.full_from_band_y) * work_from_full - 0.5);
    for (int c = 0; c < band.bgr.cols; ++c) {
      mx[c] = static_cast<float>((c + 0.5) * work_per_band_x - 0.5);
      my[c] = y;
    }
  }
  const cv::Mat& soft = work_edges.soft.empty() ? work_edges.strength : work_edges.soft;
  cv::Mat guide;
  cv::remap(soft, guide, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::threshold(guide, guide, min_guide, 0, cv::THRESH_TOZERO);
  // The band's gradient (grey, Gaussian sigma 1, Sobel) and its normal, in
  // [0, pi); its maxima along the normal, looked for under the guide only
  // (the magnitude is zeroed elsewhere: a maximum found at the guide's rim
  // has a strength below the proposals' least edge magnitude).
  cv::Mat grey;
  cv::cvtColor(band.bgr, grey, cv::COLOR_BGR2GRAY);
  grey.convertTo(grey, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(grey, grey, cv::Size(5, 5), 1.0, 1.0, cv::BORDER_REFLECT);
  cv::Mat gx, gy, magnitude, normal;
  cv::Sobel(grey, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REFLECT);
  cv::Sobel(grey, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REFLECT);
  cv::cartToPolar(gx, gy, magnitude, normal);  // normal in [0, 2 pi)
  const float pi = static_cast<float>(CV_PI);
  for (int r = 0; r < normal.rows; ++r) {
    float* o = normal.ptr<float>(r);
    for (int c = 0; c < normal.cols; ++c) o[c] = o[c] >= pi ? o[c] - pi : o[c];
  }
  magnitude.setTo(0, guide == 0);
  constexpr float kMinContrast = 0.005f;  // grey levels per px: flat floor's noise maxima are dropped
  const cv::Mat thin = SuppressNonMaxima(magnitude, normal, 1, 1.f, kMinContrast);
  EdgeMap edges;
  edges.strength = cv::Mat::zeros(guide.size(), CV_32F);
  guide.copyTo(edges.strength, thin > 0);
  edges.orientation = normal;
  return edges;
}

ProposalOptions FarFloorSearchOptions(const ProposalOptions& base, const FarFloorOptions& options,
                                      cv::Size band_size, double frame_area) {
  ProposalOptions o = base;
  const float to_band = static_cast<float>(frame_area / std::max(1, band_size.area()));
  o.min_box_area_1080p = options.min_box_area_1080p * to_band;
  o.max_box_area_1080p = options.max_box_area_1080p * to_band;
  o.max_boxes = options.max_boxes;
  o.alpha = options.alpha;
  o.refine_top = options.max_boxes;
  o.large_boxes = 0;
  o.mirror_splits = options.mirror_splits;
  return o;
}

std::vector<cv::Rect2f> ProposeOnFarFloor(const FarFloorBand& band, const EdgeMap& band_edges,
                                          const ProposalOptions& search_options) {
  std::vector<cv::Rect2f> boxes;
  if (band.empty()) return boxes;
  ORG_CHECK(band_edges.strength.size() == band.bgr.size()) << "far floor: the edges are not the band's";
  const EdgeBoxScorer scorer(band_edges, search_options);
  const std::vector<BoxProposal> props = scorer.Propose();
  const int last_row = band.bgr.rows - 1;
  for (const BoxProposal& p : props) {
    const cv::Rect2f& b = p.box;
    if (!band.top_is_border && b.y <= 0.5f) continue;
    if (!band.bottom_is_border && b.y + b.height >= last_row + 0.5f) continue;
    boxes.emplace_back(static_cast<float>(b.x * band.full_from_band_x),
                       static_cast<float>(band.full_rows.y + b.y * band.full_from_band_y),
                       static_cast<float>(b.width * band.full_from_band_x),
                       static_cast<float>(b.height * band.full_from_band_y));
  }
  return boxes;
}

}  // namespace org::detect
