// Time of `org calib intrinsics` for 25 rendered AprilGrid views at 1280x720
// (issue 5's goal: under 5 s, detection included). Rendering the views is
// set-up, not timed.
//
//   BM_DetectAndSolve        detection (libapriltag + cornerSubPix) of the 25
//                            in-memory images and the Ceres solve with covariance;
//   BM_RunCalibIntrinsics    the whole command from a folder of PNGs: reading,
//                            detection, solve, report images, calibration.yaml.

#include <unistd.h>

#include <filesystem>

#include <benchmark/benchmark.h>

#include "calib/aprilgrid_detector.h"
#include "calib/intrinsics_calibration.h"
#include "calib/intrinsics_solver.h"
#include "calib/synthetic_views.h"
#include "calib/target_render.h"
#include "core/atomic_file.h"

namespace {

using namespace org;
using namespace org::calib;

const char* kTargetYaml = "target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSize: 0.088\ntagSpacing: 0.3\n";

struct Scene {
  CalibrationTarget target = CalibrationTarget::Parse(kTargetYaml, "target.yaml");
  CameraModel camera;
  std::vector<cv::Mat> images;
  std::filesystem::path dir;

  Scene() {
    camera.width = 1280;
    camera.height = 720;
    camera.fx = 910;
    camera.fy = 908;
    camera.cx = 643;
    camera.cy = 357;
    camera.distortion = {-0.22, 0.06, 0.0005, -0.0004};
    SyntheticViewOptions o;
    o.num_views = 25;
    o.seed = 11;
    TargetViewRenderOptions r;
    r.noise_sigma = 2;
    dir = std::filesystem::temp_directory_path() / ("org_calib_bench_" + std::to_string(::getpid()));
    WriteFileAtomic(dir / "target.yaml", kTargetYaml);
    int i = 0;
    for (const Rigid3& pose : SyntheticViewPoses(target, camera, o)) {
      r.seed = ++i;
      images.push_back(RenderTargetView(target, camera, pose, r));
      WriteImageAtomic(dir / "images" / ("view_" + std::to_string(100 + i) + ".png"), images.back());
    }
  }
  ~Scene() { std::filesystem::remove_all(dir); }
};

Scene& GetScene() {
  static Scene scene;
  return scene;
}

void BM_DetectAndSolve(benchmark::State& state) {
  Scene& s = GetScene();
  double rms = 0, corners = 0, fx_error = 0;
  for (auto _ : state) {
    AprilgridDetector detector(s.target);
    std::vector<TargetView> views;
    for (size_t i = 0; i < s.images.size(); ++i) {
      views.push_back(detector.Detect(s.images[i], "view" + std::to_string(i)).view);
      corners += static_cast<double>(views.back().corners.size());
    }
    const IntrinsicsSolution sol = SolveIntrinsics(views, s.camera.width, s.camera.height, {});
    rms = sol.rms_px;
    fx_error = sol.camera.fx - s.camera.fx;
  }
  state.counters["views"] = static_cast<double>(s.images.size());
  state.counters["corners"] = corners / static_cast<double>(state.iterations());
  state.counters["rms_px"] = rms;
  state.counters["fx_error_px"] = fx_error;
}
BENCHMARK(BM_DetectAndSolve)->Unit(benchmark::kSecond)->Iterations(2);

void BM_RunCalibIntrinsics(benchmark::State& state) {
  Scene& s = GetScene();
  CalibIntrinsicsOptions o;
  o.input = s.dir / "images";
  o.target = s.dir / "target.yaml";
  o.output = s.dir / "out" / "calibration.yaml";
  o.quiet = true;
  double detect = 0, solve = 0, views = 0;
  for (auto _ : state) {
    const CalibIntrinsicsResult r = RunCalibIntrinsicsImpl(o);
    detect = r.detection_seconds;
    solve = r.solve_seconds;
    views = static_cast<double>(r.solution.num_views_used);
  }
  state.counters["detection_s"] = detect;
  state.counters["solve_s"] = solve;
  state.counters["views_used"] = views;
}
BENCHMARK(BM_RunCalibIntrinsics)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
