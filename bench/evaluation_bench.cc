// Cost of the paper's metrics for one frame (eval/evaluation.h): pixel
// TPR/FPR histograms plus the instance counts at all 201 thresholds, on a
// detector-like map (weight-decayed sum of 50 boxes) with a few GT obstacles.
//   MetricsFrame/1920        the default (union-find over nested predictions)
//   InstancesPerThreshold    connected components per distinct threshold
//   AuthorsRule              --mifp-compat authors (per threshold, per column)

#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "eval/evaluation.h"

namespace {

void MakeFrame(int width, cv::Mat* map, cv::Mat* label) {
  const int height = width * 9 / 16;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> x(0, width - 1), y(height / 3, height - 1);
  std::uniform_int_distribution<int> w(width / 40, width / 6);
  std::uniform_real_distribution<float> score(0.25f, 1.f);
  *label = cv::Mat::ones(height, width, CV_8U);
  (*label)(cv::Rect(0, 0, width, height / 3)).setTo(0);  // walls: unlabelled
  for (int i = 0; i < 5; ++i) {
    cv::ellipse(*label, cv::Point(x(rng), y(rng)), cv::Size(w(rng) / 2, w(rng) / 3), 0, 0, 360, cv::Scalar(2 + i), cv::FILLED);
  }
  *map = cv::Mat::zeros(height, width, CV_32F);
  for (int i = 0; i < 50; ++i) {
    const cv::Rect r = cv::Rect(x(rng), y(rng), w(rng), w(rng)) & cv::Rect(0, 0, width, height);
    (*map)(r) += score(rng) / (1 + i % 4);
  }
  double max_value;
  cv::minMaxLoc(*map, nullptr, &max_value);
  *map /= max_value;
}

void BM_MetricsFrame(benchmark::State& state) {
  cv::Mat map, label;
  MakeFrame(static_cast<int>(state.range(0)), &map, &label);
  for (auto _ : state) {
    org::eval::MetricsAccumulator acc;
    acc.AddFrame(map, label);
    benchmark::DoNotOptimize(acc.Curve());
  }
}
BENCHMARK(BM_MetricsFrame)->Arg(640)->Arg(1920)->Unit(benchmark::kMillisecond);

void BM_InstancesPerThreshold(benchmark::State& state) {
  cv::Mat map, label;
  MakeFrame(static_cast<int>(state.range(0)), &map, &label);
  for (auto _ : state) benchmark::DoNotOptimize(org::eval::CountInstancesPerThreshold(map, label, {}));
}
BENCHMARK(BM_InstancesPerThreshold)->Arg(640)->Arg(1920)->Unit(benchmark::kMillisecond);

void BM_AuthorsRule(benchmark::State& state) {
  cv::Mat map, label;
  MakeFrame(static_cast<int>(state.range(0)), &map, &label);
  org::eval::EvaluationOptions options;
  options.mifp_rule = org::eval::MifpRule::kAuthorsCode;
  for (auto _ : state) benchmark::DoNotOptimize(org::eval::CountInstances(map, label, options));
}
BENCHMARK(BM_AuthorsRule)->Arg(640)->Arg(1920)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
