// Speed of detector stages 1-3 (edge map, edge points, box proposals) at
// 1920x1080 and at working resolutions, on a rendered frame (sim renderer at
// 960x540, resized; a corridor with tiles, a strong reflection and three
// obstacles), with OpenCV's EdgeBoxes on the same edge map for reference,
// and of stage 5 (forward-backward LK) on a rendered pair at 640x360, and
// of the map's area opening (stage 9b).
//
//   detect_stages_bench [--benchmark_filter=...]
//
// Counters: boxes = proposals returned, points = edge points, groups = edge
// groups, candidates = sliding windows looked at, bounded = of them with
// O(1) upper bounds >= their threshold (searched), scored = of those >= it (the
// best refine_top refined), *_ms = wall time of the phases, cpu_ms = CPU time of
// all threads (robust when the machine is shared), threshold = the screening
// threshold of rank pruning, retried = 1 when it had to screen again.
// BM_Proposals/W/N/R/P: width W, max_boxes N (the detector uses 3000),
// refine_top R (-1 = the default), rank pruning P (1 = on, the default).
// BM_Tracking/P/W/I: see there.

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edgeboxes.hpp>

#include "detect/area_opening.h"
#include "detect/box_proposals.h"
#include "detect/edge_map.h"
#include "detect/edge_points.h"
#include "detect/point_tracker.h"
#include "sim/sim_sequence.h"

namespace {

using namespace org;

// The benchmarks' scene: a 960 x 540 corridor on reflective tiles with a
// box, a bottle and a stool, `frames` frames `step` m apart.
sim::SimSequenceSpec BenchSpec(int frames, double step) {
  sim::SimSequenceSpec spec;
  spec.width = 960;
  spec.height = 540;
  spec.frames = frames;
  spec.step = step;
  spec.kind = sim::SceneKind::kCorridor;
  spec.floor = sim::FloorFamily::kTiles;
  spec.reflection_strength = 0.6;
  spec.obstacles = {sim::ObstacleType::kBox, sim::ObstacleType::kBottle, sim::ObstacleType::kStool};
  spec.obstacle_distance = 1.8;
  return spec;
}

const cv::Mat& RenderedFrame() {
  static const cv::Mat frame = sim::RenderSimSequence(BenchSpec(1, sim::SimSequenceSpec().step)).images.at(0);
  return frame;
}

cv::Mat FrameAt(int width) {
  const int height = width * 9 / 16;
  cv::Mat out;
  cv::resize(RenderedFrame(), out, cv::Size(width, height), 0, 0, width < 960 ? cv::INTER_AREA : cv::INTER_CUBIC);
  return out;
}

// Two frames 8 cm apart (960 x 540, resized to 640 x 360, grey) and the
// edge points of the later one.
struct TrackingPair {
  cv::Mat gray_s, gray_t;
  std::vector<cv::Point2f> points;
};
const TrackingPair& RenderedPair() {
  static const TrackingPair pair = [] {
    const sim::SimSequence seq = sim::RenderSimSequence(BenchSpec(2, 0.08));
    TrackingPair p;
    cv::Mat small;
    cv::resize(seq.images[0], small, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, p.gray_s, cv::COLOR_BGR2GRAY);
    cv::resize(seq.images[1], small, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, p.gray_t, cv::COLOR_BGR2GRAY);
    for (const auto& e : detect::SelectEdgePoints(detect::CreateEdgeDetector({})->Detect(small))) {
      p.points.push_back(e.pixel);
    }
    return p;
  }();
  return pair;
}

// BM_Tracking/P/W/I: forward-backward LK of at most P edge points (evenly
// subsampled), window W, I iterations per level, at 640 x 360. Agreement
// with the reference (all points, 21 px, 30 iterations) on the same points:
// ok = share tracked both ways, dev_px = mean |a - a_ref| over points
// tracked in both, far = share of those more than 1 px apart.
void BM_Tracking(benchmark::State& state) {
  const TrackingPair& pair = RenderedPair();
  auto track = [&](int max_points, int window, int iterations) {
    detect::TrackerOptions o;
    o.max_points = max_points;
    o.window = window;
    o.max_iterations = iterations;
    const auto keep = detect::SubsampleIndices(pair.points.size(), o.max_points);
    std::vector<cv::Point2f> points;
    for (size_t i : keep) points.push_back(pair.points[i]);
    const auto t = detect::BuildTrackingImage(pair.gray_t, o), s = detect::BuildTrackingImage(pair.gray_s, o);
    return std::make_pair(keep, detect::TrackPoints(t, s, points, o));
  };
  static const auto reference = track(0, 21, 30).second;
  detect::TrackerOptions o;
  o.max_points = static_cast<int>(state.range(0));
  o.window = static_cast<int>(state.range(1));
  o.max_iterations = static_cast<int>(state.range(2));
  const auto t_img = detect::BuildTrackingImage(pair.gray_t, o), s_img = detect::BuildTrackingImage(pair.gray_s, o);
  const auto keep = detect::SubsampleIndices(pair.points.size(), o.max_points);
  std::vector<cv::Point2f> points;
  for (size_t i : keep) points.push_back(pair.points[i]);
  std::vector<detect::TrackedPoint> tracks;
  double cpu = 0;
  for (auto _ : state) {
    const std::clock_t cpu_start = std::clock();
    tracks = detect::TrackPoints(t_img, s_img, points, o);
    cpu += 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    benchmark::DoNotOptimize(tracks.data());
  }
  double ok = 0, both = 0, dev = 0, far = 0;
  for (size_t k = 0; k < keep.size(); ++k) {
    const detect::TrackedPoint& r = reference[keep[k]];
    ok += tracks[k].ok;
    if (!tracks[k].ok || !r.ok) continue;
    const double d = cv::norm(tracks[k].a - r.a);
    ++both;
    dev += d;
    far += d > 1.0;
  }
  state.counters["cpu_ms"] = cpu / static_cast<double>(state.iterations());
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["ok"] = ok / std::max<size_t>(1, keep.size());
  state.counters["dev_px"] = dev / std::max(1.0, both);
  state.counters["far"] = far / std::max(1.0, both);
}

void BM_Downscale1080p(benchmark::State& state) {
  const cv::Mat full = FrameAt(1920);
  const int width = static_cast<int>(state.range(0));
  cv::Mat out;
  for (auto _ : state) {
    cv::resize(full, out, cv::Size(width, width * 9 / 16), 0, 0, cv::INTER_AREA);
    benchmark::DoNotOptimize(out.data);
  }
}

void BM_EdgeMap(benchmark::State& state) {
  const cv::Mat image = FrameAt(static_cast<int>(state.range(0)));
  const auto detector = detect::CreateEdgeDetector({});
  for (auto _ : state) {
    detect::EdgeMap edges = detector->Detect(image);
    benchmark::DoNotOptimize(edges.strength.data);
  }
}

void BM_EdgePoints(benchmark::State& state) {
  const detect::EdgeMap edges = detect::CreateEdgeDetector({})->Detect(FrameAt(static_cast<int>(state.range(0))));
  size_t points = 0;
  for (auto _ : state) {
    points = detect::SelectEdgePoints(edges).size();
    benchmark::DoNotOptimize(points);
  }
  state.counters["points"] = static_cast<double>(points);
}

void BM_Proposals(benchmark::State& state) {
  const detect::EdgeMap edges = detect::CreateEdgeDetector({})->Detect(FrameAt(static_cast<int>(state.range(0))));
  detect::ProposalStats stats;
  size_t boxes = 0;
  double setup = 0, screen = 0, refine = 0, nms = 0, cpu = 0;
  for (auto _ : state) {
    const std::clock_t cpu_start = std::clock();  // all threads: robust when the machine is shared
    const auto start = std::chrono::steady_clock::now();
    detect::ProposalOptions options;
    options.max_boxes = static_cast<int>(state.range(1));  // the detector passes its max_proposals (3000)
    if (state.range(2) >= 0) options.refine_top = static_cast<int>(state.range(2));
    options.rank_pruning = state.range(3) != 0;
    const detect::EdgeBoxScorer scorer(edges, options);
    setup += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    boxes = scorer.Propose(&stats).size();
    benchmark::DoNotOptimize(boxes);
    screen += stats.screen_ms;
    refine += stats.refine_ms;
    nms += stats.nms_ms;
    cpu += 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["setup_ms"] = setup / n;
  state.counters["screen_ms"] = screen / n;
  state.counters["refine_ms"] = refine / n;
  state.counters["nms_ms"] = nms / n;
  state.counters["cpu_ms"] = cpu / n;  // CPU time of all threads
  state.counters["boxes"] = static_cast<double>(boxes);
  state.counters["groups"] = stats.groups;
  state.counters["candidates"] = static_cast<double>(stats.candidates);
  state.counters["bounded"] = static_cast<double>(stats.bounded);  // windows with bound >= min_score
  state.counters["scored"] = static_cast<double>(stats.scored);    // of them >= the threshold
  state.counters["threshold"] = stats.threshold;
  state.counters["retried"] = stats.retried;
}

void BM_Stages123(benchmark::State& state) {
  const cv::Mat image = FrameAt(static_cast<int>(state.range(0)));
  const auto detector = detect::CreateEdgeDetector({});
  for (auto _ : state) {
    const detect::EdgeMap edges = detector->Detect(image);
    benchmark::DoNotOptimize(detect::SelectEdgePoints(edges).size());
    benchmark::DoNotOptimize(detect::ProposeBoxes(edges).size());
  }
}

void BM_OpenCvEdgeBoxes(benchmark::State& state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(0)) * 9 / 16);
  const detect::EdgeMap edges = detect::CreateEdgeDetector({})->Detect(FrameAt(size.width));
  const detect::ProposalOptions o;
  auto reference = cv::ximgproc::createEdgeBoxes(o.alpha, o.beta, o.eta, o.min_score, o.max_boxes, o.edge_min_mag,
                                                 o.edge_merge_thr, o.cluster_min_mag, o.max_aspect_ratio,
                                                 detect::MinBoxArea(o, size), o.gamma, o.kappa);
  std::vector<cv::Rect> boxes;
  for (auto _ : state) {
    reference->getBoundingBoxes(edges.strength, edges.orientation, boxes);
    benchmark::DoNotOptimize(boxes.data());
  }
  state.counters["boxes"] = static_cast<double>(boxes.size());
}

// Stage 9b: the map's area opening at 3e-4 of the image, on a map like the
// detector's (50 boxes of random scores over a W x 9W/16 grid, normalised).
void BM_AreaOpening(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0)), height = width * 9 / 16;
  cv::RNG rng(3);
  cv::Mat map(height, width, CV_32F, cv::Scalar(0));
  for (int i = 0; i < 50; ++i) {
    const int w = rng.uniform(width / 40, width / 6), h = rng.uniform(height / 40, height / 4);
    map(cv::Rect(rng.uniform(0, width - w), rng.uniform(0, height - h), w, h)) += rng.uniform(0.25f, 1.0f);
  }
  cv::normalize(map, map, 0, 1, cv::NORM_MINMAX);
  const int min_area = static_cast<int>(3e-4 * width * height);
  for (auto _ : state) benchmark::DoNotOptimize(detect::AreaOpening(map, min_area).data);
}

BENCHMARK(BM_AreaOpening)->Arg(640)->Arg(1920)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Downscale1080p)->Arg(640)->Arg(960)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EdgeMap)->Arg(640)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EdgePoints)->Arg(640)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Proposals)
    ->Args({640, 3000, -1, 1})
    ->Args({640, 3000, -1, 0})
    ->Args({640, 3000, 1, 1})
    ->Args({640, 10000, -1, 1})
    ->Args({960, 10000, -1, 1})
    ->Args({1920, 10000, -1, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Tracking)
    ->Args({0, 21, 30})
    ->Args({6000, 21, 30})
    ->Args({3000, 21, 30})
    ->Args({3000, 21, 20})
    ->Args({3000, 21, 10})
    ->Args({3000, 15, 30})
    ->Args({3000, 17, 30})
    ->Args({2000, 21, 30})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stages123)->Arg(640)->Arg(960)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvEdgeBoxes)->Arg(640)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
