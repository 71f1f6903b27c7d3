// Quality of the edge and proposal stages on rendered frames (measurement,
// not a test): which edge variant and which working resolution to use.
//
// Renders frames of the sim renderer (several scene kinds, floor families,
// reflection strengths, sharp and glossy mirrors, one to three obstacles)
// and reports per variant and resolution:
//  - boundary precision / recall / F at 2 px tolerance against the label
//    boundaries (any change of label: obstacle, floor, background), at the
//    best threshold over the whole set (ODS-like), and the recall of the
//    obstacle outlines alone at that threshold;
//  - proposal recall: share of obstacle instances (8-connected components of
//    label > 1, at least 0.1 % of the image) with a proposal of IoU >= 0.7
//    (and 0.5) among the top 100 and top 1000;
//  - milliseconds per stage (this machine, 2 cores shared).
//
// Usage: edge_quality_bench [frames_per_config=1] [width=960] [only=all]
//   only: "default" runs the default variant (multi-scale Lab 1,2,4) at 640
//   px alone (the proposal recall the speed work must keep).

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "detect/box_proposals.h"
#include "detect/edge_map.h"
#include "detect/edge_points.h"
#include "sim/sim_sequence.h"

namespace {

using namespace org;
using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct RenderedFrame {
  cv::Mat bgr, label;
};

std::vector<RenderedFrame> RenderFrames(int width, int per_config) {
  std::vector<RenderedFrame> frames;
  const std::vector<sim::SceneKind> kinds = {sim::SceneKind::kCorridor, sim::SceneKind::kHall, sim::SceneKind::kOffice};
  const std::vector<sim::FloorFamily> floors = {sim::FloorFamily::kTiles, sim::FloorFamily::kMarble,
                                                sim::FloorFamily::kWood, sim::FloorFamily::kPlain};
  const std::vector<std::vector<sim::ObstacleType>> obstacles = {
      {sim::ObstacleType::kBox, sim::ObstacleType::kBottle},
      {sim::ObstacleType::kStool},
      {sim::ObstacleType::kPhone, sim::ObstacleType::kWallet, sim::ObstacleType::kBox},
      {sim::ObstacleType::kCable, sim::ObstacleType::kBox}};
  int config = 0;
  for (size_t k = 0; k < kinds.size(); ++k) {
    for (size_t f = 0; f < floors.size(); ++f, ++config) {
      sim::SimSequenceSpec spec;
      spec.width = width;
      spec.height = width * 9 / 16;
      spec.frames = per_config;
      spec.step = 0.15;
      spec.kind = kinds[k];
      spec.floor = floors[f];
      spec.reflection_strength = 0.3 + 0.15 * (config % 4);
      spec.gloss_roughness = config % 3 == 0 ? 0.015 : 0.0;
      spec.obstacles = obstacles[config % obstacles.size()];
      spec.obstacle_distance = 1.5 + 0.25 * (config % 3);
      spec.obstacle_lateral = 0.1 * ((config % 5) - 2);
      spec.seed = 100 + config;
      const sim::SimSequence seq = sim::RenderSimSequence(spec);
      for (size_t i = 0; i < seq.images.size(); ++i) frames.push_back({seq.images[i], seq.labels[i]});
    }
  }
  return frames;
}

// Pixels whose 4-neighbour has another label.
cv::Mat LabelBoundaries(const cv::Mat& label, bool obstacles_only) {
  cv::Mat b(label.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < label.rows; ++y) {
    for (int x = 0; x < label.cols; ++x) {
      const uchar l = label.at<uchar>(y, x);
      bool edge = false;
      if (x + 1 < label.cols && label.at<uchar>(y, x + 1) != l) edge = true;
      if (y + 1 < label.rows && label.at<uchar>(y + 1, x) != l) edge = true;
      if (x > 0 && label.at<uchar>(y, x - 1) != l) edge = true;
      if (y > 0 && label.at<uchar>(y - 1, x) != l) edge = true;
      if (edge && (!obstacles_only || l >= 2)) b.at<uchar>(y, x) = 255;
    }
  }
  return b;
}

std::vector<cv::Rect> Instances(const cv::Mat& label) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(label > 1, labels, stats, centroids, 8, CV_32S);
  std::vector<cv::Rect> out;
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) < 0.001 * label.total()) continue;
    out.emplace_back(stats.at<int>(i, 0), stats.at<int>(i, 1), stats.at<int>(i, 2), stats.at<int>(i, 3));
  }
  return out;
}

float IoU(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  return inter / (a.area() + b.area() - inter);
}

struct Variant {
  std::string name;
  detect::EdgeOptions options;
};

constexpr int kThresholds = 20;

struct Tally {
  // Per threshold: matched edge pixels, edge pixels, matched boundary pixels, obstacle outline matched.
  std::vector<double> edge_hit = std::vector<double>(kThresholds, 0), edge_all = std::vector<double>(kThresholds, 0);
  std::vector<double> gt_hit = std::vector<double>(kThresholds, 0), obst_hit = std::vector<double>(kThresholds, 0);
  double gt_all = 0, obst_all = 0;
  int instances = 0, r100_7 = 0, r1000_7 = 0, r100_5 = 0, r1000_5 = 0;
  double ms_edges = 0, ms_points = 0, ms_boxes = 0;
  size_t boxes = 0, points = 0;
  int frames = 0;
};

void Evaluate(const detect::EdgeDetector& detector, const RenderedFrame& frame, Tally* t) {
  const auto t0 = Clock::now();
  const detect::EdgeMap edges = detector.Detect(frame.bgr);
  const auto t1 = Clock::now();
  const std::vector<detect::EdgePoint> points = detect::SelectEdgePoints(edges);
  const auto t2 = Clock::now();
  const std::vector<detect::BoxProposal> boxes = detect::ProposeBoxes(edges);
  const auto t3 = Clock::now();
  t->ms_edges += Ms(t0, t1);
  t->ms_points += Ms(t1, t2);
  t->ms_boxes += Ms(t2, t3);
  t->boxes += boxes.size();
  t->points += points.size();
  ++t->frames;

  const cv::Mat gt = LabelBoundaries(frame.label, false);
  const cv::Mat obst = LabelBoundaries(frame.label, true);
  cv::Mat gt_near, kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));  // 2 px
  cv::dilate(gt, gt_near, kernel);
  t->gt_all += cv::countNonZero(gt);
  t->obst_all += cv::countNonZero(obst);
  for (int k = 0; k < kThresholds; ++k) {
    const double thr = 0.05 * k;
    const cv::Mat on = edges.strength > thr;
    cv::Mat on_near;
    cv::dilate(on, on_near, kernel);
    t->edge_all[k] += cv::countNonZero(on);
    t->edge_hit[k] += cv::countNonZero(on & gt_near);
    t->gt_hit[k] += cv::countNonZero(gt & on_near);
    t->obst_hit[k] += cv::countNonZero(obst & on_near);
  }
  for (const cv::Rect& inst : Instances(frame.label)) {
    ++t->instances;
    float best100 = 0, best1000 = 0;
    for (size_t i = 0; i < boxes.size() && i < 1000; ++i) {
      const float iou = IoU(boxes[i].box, cv::Rect2f(inst));
      if (i < 100) best100 = std::max(best100, iou);
      best1000 = std::max(best1000, iou);
    }
    t->r100_7 += best100 >= 0.7f;
    t->r1000_7 += best1000 >= 0.7f;
    t->r100_5 += best100 >= 0.5f;
    t->r1000_5 += best1000 >= 0.5f;
  }
}

void Report(const std::string& name, int width, const Tally& t) {
  int best = 0;
  double best_f = -1, best_p = 0, best_r = 0;
  for (int k = 0; k < kThresholds; ++k) {
    const double p = t.edge_all[k] > 0 ? t.edge_hit[k] / t.edge_all[k] : 0;
    const double r = t.gt_hit[k] / std::max(1.0, t.gt_all);
    const double f = p + r > 0 ? 2 * p * r / (p + r) : 0;
    if (f > best_f) {
      best_f = f;
      best = k;
      best_p = p;
      best_r = r;
    }
  }
  const double obst_r = t.obst_hit[best] / std::max(1.0, t.obst_all);
  const double obst_r0 = t.obst_hit[1] / std::max(1.0, t.obst_all);
  const double n = std::max(1, t.instances);
  std::printf("%-28s %5d | thr %.2f P %.3f R %.3f F %.3f | obstR %.3f (@0.05 %.3f) | prop R@100 %.2f/%.2f R@1000 %.2f/%.2f (IoU .7/.5, n=%d) | ms edges %.1f points %.1f boxes %.1f | %zu boxes %zu pts /frame\n",
              name.c_str(), width, 0.05 * best, best_p, best_r, best_f, obst_r, obst_r0, t.r100_7 / n, t.r100_5 / n,
              t.r1000_7 / n, t.r1000_5 / n, t.instances, t.ms_edges / t.frames, t.ms_points / t.frames,
              t.ms_boxes / t.frames, t.boxes / t.frames, t.points / t.frames);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const int per_config = argc > 1 ? std::atoi(argv[1]) : 1;
  const int render_width = argc > 2 ? std::atoi(argv[2]) : 960;
  const bool default_only = argc > 3 && std::string(argv[3]) == "default";
  const auto t0 = Clock::now();
  const std::vector<RenderedFrame> frames = RenderFrames(render_width, per_config);
  std::printf("rendered %zu frames at %d px wide in %.1f s\n", frames.size(), render_width, Ms(t0, Clock::now()) / 1000);

  std::vector<Variant> variants;
  {
    Variant v{"single-scale RGB s=1", {}};
    v.options.gradient.sigmas = {1.0};
    v.options.gradient.lab = false;
    variants.push_back(v);
  }
  { variants.push_back({"multi-scale Lab 1,2,4", {}}); }
  {
    Variant v{"multi-scale Lab 1,2", {}};
    v.options.gradient.sigmas = {1.0, 2.0};
    variants.push_back(v);
  }
  {
    Variant v{"multi-scale RGB 1,2,4", {}};
    v.options.gradient.lab = false;
    variants.push_back(v);
  }
  {
    Variant v{"multi-scale Lab + fragments", {}};
    v.options.gradient.aggregation = detect::EdgeAggregation::kFragments;
    variants.push_back(v);
  }
  {
    Variant v{"multi-scale Lab, Dollar NMS", {}};
    v.options.gradient.nms_along_gradient = false;
    variants.push_back(v);
  }
  if (default_only) variants = {{"multi-scale Lab 1,2,4", {}}};
  const std::vector<int> widths = default_only ? std::vector<int>{640} : std::vector<int>{640, render_width};
  for (int width : widths) {
    std::vector<RenderedFrame> scaled;
    for (const RenderedFrame& f : frames) {
      if (width == f.bgr.cols) {
        scaled.push_back(f);
        continue;
      }
      RenderedFrame s;
      const cv::Size size(width, width * f.bgr.rows / f.bgr.cols);
      cv::resize(f.bgr, s.bgr, size, 0, 0, cv::INTER_AREA);
      cv::resize(f.label, s.label, size, 0, 0, cv::INTER_NEAREST);
      scaled.push_back(s);
    }
    for (const Variant& v : variants) {
      auto detector = detect::CreateEdgeDetector(v.options);
      Tally t;
      for (const RenderedFrame& f : scaled) Evaluate(*detector, f, &t);
      Report(v.name, width, t);
    }
  }
  return 0;
}
