// Rendering speed of the sim renderer (frames per second) at 640x360 and
// 1920x1080, on a generated scene with obstacles, as `org sim dataset`
// renders it (one ray per pixel, shadows, floor mirror, TBB over rows).
// Goals (issue 3): >= 5 frames/s at 640x360, <= 2 s per frame at 1920x1080.
//
//   build-*/bench/sim_bench [--benchmark_filter=...]
// Set ORG_SIM_BENCH_PNG=/path/prefix to also write the rendered frames.

#include <sys/resource.h>

#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include "sim/renderer.h"
#include "sim/rig.h"
#include "sim/scene_generator.h"

namespace {

using namespace org::sim;

// CPU seconds of this process, all threads (user + system): per frame it is
// less sensitive than the wall clock to other processes sharing the cores.
double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

struct BenchScene {
  Scene scene;
  org::CalibrationBundle rig;
  org::Rigid3 odom_from_camera;
};

BenchScene MakeBenchScene(SceneKind kind, int width, int height) {
  SimRng rng(42);
  SceneGeneratorOptions options;
  options.glossy_probability = 0.0;
  options.dim_probability = 0.0;
  Room room = GenerateRoomOf(options, 1, kind, FloorFamily::kTiles, rng);
  BenchScene b;
  b.scene = std::move(room.scene);
  b.scene.reflection_strength = 0.5;
  RigOptions rig;
  rig.width = width;
  rig.height = height;
  b.rig = GenerateRig(rig, rng);
  const org::Rigid3 base = org::PlanarPose(room.drive_area.x_min + 0.5, 0.0, 0.0);
  b.odom_from_camera = base * b.rig.base_from_camera;
  ObstacleOptions obstacles;
  obstacles.min_count = obstacles.max_count = 4;
  AddObstacles(obstacles, {b.odom_from_camera}, HorizontalFov(b.rig.camera), room.drive_area, &b.scene, rng);
  b.scene.Build();
  return b;
}

// `look`: every camera effect of --randomize-look on (defocus, vignetting,
// shot noise, white balance; JPEG is the generator's, not timed here).
void RenderBench(benchmark::State& state, SceneKind kind, int width, int height, bool glossy, bool look = false) {
  BenchScene b = MakeBenchScene(kind, width, height);
  if (glossy) b.scene.gloss_roughness = 0.02;
  const CameraRays rays(b.rig.camera);
  RenderOptions options;
  if (look) {
    options.defocus_radius_px = 1.0;
    options.vignetting = 0.3;
    options.shot_noise = 0.001;
    options.white_balance = Eigen::Vector3f(1.1f, 1.0f, 0.9f);
  }
  RenderedView view;
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    view = RenderView(b.scene, b.rig.camera, b.odom_from_camera, options, &rays);
    benchmark::DoNotOptimize(view.bgr.data);
  }
  const double frames = static_cast<double>(state.iterations());
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  // All threads' CPU time per frame; on 2 idle cores wall ~ cpu_s_per_frame / 2.
  state.counters["cpu_s_per_frame"] = (ProcessCpuSeconds() - cpu_start) / frames;
  if (const char* prefix = std::getenv("ORG_SIM_BENCH_PNG")) {
    cv::imwrite(std::string(prefix) + "_" + SceneKindToString(kind) + "_" + std::to_string(width) + ".png", view.bgr);
  }
}

void BM_Render640x360Corridor(benchmark::State& s) { RenderBench(s, SceneKind::kCorridor, 640, 360, false); }
void BM_Render640x360Hall(benchmark::State& s) { RenderBench(s, SceneKind::kHall, 640, 360, false); }
void BM_Render640x360Office(benchmark::State& s) { RenderBench(s, SceneKind::kOffice, 640, 360, false); }
void BM_Render640x360HallGlossy(benchmark::State& s) { RenderBench(s, SceneKind::kHall, 640, 360, true); }
void BM_Render1920x1080Hall(benchmark::State& s) { RenderBench(s, SceneKind::kHall, 1920, 1080, false); }
void BM_Render640x360HallLook(benchmark::State& s) { RenderBench(s, SceneKind::kHall, 640, 360, false, true); }

BENCHMARK(BM_Render640x360Corridor)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render640x360Hall)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render640x360Office)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render640x360HallGlossy)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Render1920x1080Hall)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(BM_Render640x360HallLook)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
