// Times of the rig calibration (issue 6) on synthetic inputs made in process
// (tests/calib/rig_synthetic.h; making them is set-up, not timed):
//
//   BM_OdomCamera/N        motion pairs, the closed-form planar hand-eye and
//                          the joint Ceres refinement with covariance over a
//                          drive of N frames (~88 corners per frame);
//   BM_OdomCameraClosedForm/N   motion pairs and the closed form only;
//   BM_Ground/P            the ground plane from P floor point pairs with
//                          +-1 px noise (homography, RANSAC above 4 pairs,
//                          decomposition, refinement, sigma).
// Counters report the errors against the known answer, so a faster but worse
// change shows.

#include <map>

#include <benchmark/benchmark.h>

#include "calib/ground_from_pairs.h"
#include "calib/motion_pairs.h"
#include "calib/odom_camera_refinement.h"
#include "calib/planar_hand_eye.h"
#include "tests/calib/rig_synthetic.h"

namespace {

using namespace org;
using namespace org::calib;
using org::calib::testing::kDeg;

const testing::SyntheticDrive& Drive(int frames) {
  static std::map<int, testing::SyntheticDrive> drives;
  auto it = drives.find(frames);
  if (it == drives.end()) {
    testing::DriveOptions o;
    o.frames = frames;
    it = drives.emplace(frames, testing::SimulateDrive(testing::SyntheticRig{}, o)).first;
  }
  return it->second;
}

void BM_OdomCamera(benchmark::State& state) {
  const testing::SyntheticRig rig;
  const testing::SyntheticDrive& drive = Drive(static_cast<int>(state.range(0)));
  OdomCameraRefinementResult r;
  for (auto _ : state) {
    const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
    const PlanarHandEyeResult init = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
    r = RefineOdomCamera(rig.camera, drive.frames, init, WheelOdometryParams{}, OdomCameraRefinementOptions{});
  }
  state.counters["frames_used"] = static_cast<double>(r.frames_used.size());
  state.counters["corners"] = r.num_corners;
  state.counters["rot_err_deg"] = AngleBetween(r.base_from_camera.rotation, rig.BaseFromCamera().rotation) / kDeg;
  state.counters["xy_err_mm"] = (r.base_from_camera.translation - rig.translation).head<2>().norm() * 1000;
  state.counters["iterations"] = r.iterations;
}
BENCHMARK(BM_OdomCamera)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_OdomCameraClosedForm(benchmark::State& state) {
  const testing::SyntheticRig rig;
  const testing::SyntheticDrive& drive = Drive(static_cast<int>(state.range(0)));
  PlanarHandEyeResult init;
  for (auto _ : state) {
    const MotionPairSelection sel = SelectMotionPairs(drive.frames, MotionPairOptions{});
    init = SolvePlanarHandEye(sel.pairs, rig.translation.z(), PlanarHandEyeOptions{});
  }
  state.counters["pairs_inliers"] = init.num_inliers;
  state.counters["rot_err_deg"] = AngleBetween(init.base_from_camera.rotation, rig.BaseFromCamera().rotation) / kDeg;
}
BENCHMARK(BM_OdomCameraClosedForm)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);

void BM_Ground(benchmark::State& state) {
  testing::SyntheticRig rig;
  rig.camera = testing::OrgLikeCamera();
  rig.angles = {1.0 * kDeg, 20.0 * kDeg, -1.0 * kDeg};
  rig.translation = Eigen::Vector3d(0.1, 0.02, 0.6);
  const int pairs = static_cast<int>(state.range(0));
  const auto g = testing::MakeGroundPairs(rig, PlanarPose(0, 0, 0), PlanarPose(-0.8, 0.05, 8 * kDeg), pairs, 1.0, 7);
  GroundFromPairsResult r;
  for (auto _ : state) r = EstimateGroundFromPairs(g.input, GroundFromPairsOptions{});
  state.counters["pairs"] = static_cast<double>(g.input.pairs.size());
  state.counters["inliers"] = r.num_inliers;
  state.counters["normal_err_deg"] = NormalAngle(r.ground, g.truth) / kDeg;
  state.counters["normal_sigma_deg"] = r.normal_sigma_deg;
  state.counters["d_err_mm"] = (r.ground.distance - g.truth.distance) * 1000;
  state.counters["d_sigma_mm"] = r.distance_sigma_m * 1000;
}
BENCHMARK(BM_Ground)->Arg(8)->Arg(50)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
