// Speed of detector stages 1-3 (edge map, edge points, box proposals) at
// 1920x1080 and at working resolutions, on a rendered frame (sim renderer at
// 960x540, resized; a corridor with tiles, a strong reflection and three
// obstacles), with OpenCV's EdgeBoxes on the same edge map for reference.
//
//   detect_stages_bench [--benchmark_filter=...]
//
// Counters: boxes = proposals returned, points = edge points, groups = edge
// groups, candidates = sliding windows looked at, bounded = of them with an
// upper bound >= min_score (searched), scored = of those >= min_score (the
// best refine_top refined), *_ms = wall time of the phases, cpu_ms = CPU time of
// all threads (robust when the machine is shared). BM_Proposals/W/N: width W,
// max_boxes N (the detector uses 3000).

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edgeboxes.hpp>

#include "detect/box_proposals.h"
#include "detect/edge_map.h"
#include "detect/edge_points.h"
#include "sim/sim_sequence.h"

namespace {

using namespace org;

const cv::Mat& RenderedFrame() {
  static const cv::Mat frame = [] {
    sim::SimSequenceSpec spec;
    spec.width = 960;
    spec.height = 540;
    spec.frames = 1;
    spec.kind = sim::SceneKind::kCorridor;
    spec.floor = sim::FloorFamily::kTiles;
    spec.reflection_strength = 0.6;
    spec.obstacles = {sim::ObstacleType::kBox, sim::ObstacleType::kBottle, sim::ObstacleType::kStool};
    spec.obstacle_distance = 1.8;
    return sim::RenderSimSequence(spec).images.at(0);
  }();
  return frame;
}

cv::Mat FrameAt(int width) {
  const int height = width * 9 / 16;
  cv::Mat out;
  cv::resize(RenderedFrame(), out, cv::Size(width, height), 0, 0, width < 960 ? cv::INTER_AREA : cv::INTER_CUBIC);
  return out;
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
  state.counters["scored"] = static_cast<double>(stats.scored);    // of them >= min_score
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

BENCHMARK(BM_Downscale1080p)->Arg(640)->Arg(960)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EdgeMap)->Arg(640)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EdgePoints)->Arg(640)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Proposals)
    ->Args({640, 3000})
    ->Args({640, 10000})
    ->Args({960, 10000})
    ->Args({1920, 10000})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stages123)->Arg(640)->Arg(960)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvEdgeBoxes)->Arg(640)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
