#include "calib/rig_calibration.h"

#include <cmath>
#include <memory>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "calib/rig_report.h"
#include "calib/target_view_pose.h"
#include "calib/wheel_odometry.h"
#include "capture/dataset/calibration_target.h"
#include "capture/dataset/ground_pairs.h"
#include "core/atomic_file.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/fixed_format.h"
#include "core/ground_homography.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/version.h"
#include "core/yaml_fields.h"

namespace org::calib {
namespace {

namespace fs = std::filesystem;
constexpr double kRadToDeg = 180.0 / M_PI;

YAML::Node StringList(const std::vector<std::string>& items) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const std::string& s : items) n.push_back(s);
  return n;
}

// True when `org calib ground` wrote the bundle's ground section (its
// provenance entry is there). Every step checks IsDefined() first: yaml-cpp
// throws on the type of a missing key's node.
bool GroundWasMeasured(const CalibrationBundle& bundle) {
  const YAML::Node& doc = bundle.document;
  if (!doc.IsDefined() || !doc.IsMap()) return false;
  const YAML::Node prov = doc["provenance"];
  if (!prov.IsDefined() || !prov.IsMap()) return false;
  const YAML::Node ground = prov["ground"];
  return ground.IsDefined() && !ground.IsNull();
}

TargetViewSource MakeDetectorSource(const CalibrationTarget& target, const CalibOdomCameraOptions& options) {
  if (target.type == TargetType::kAprilgrid) {
    auto detector = std::make_shared<AprilgridDetector>(target, options.aprilgrid);
    return [detector](size_t i, const Sequence& s) { return detector->Detect(s.ReadImage(i), s.frames()[i].name).view; };
  }
  return [target, cb = options.checkerboard](size_t i, const Sequence& s) {
    return DetectCheckerboard(s.ReadImage(i), target, cb, s.frames()[i].name);
  };
}

Sequence OpenOneSequence(const fs::path& path) {
  const DatasetSelection sel = ResolveDatasetPath(path);
  if (sel.sequences.size() != 1) {
    std::string list;
    for (const SequenceId& id : sel.sequences) list += " " + id.ToString();
    throw UsageError(path.string() + ": expected one recording, found " + std::to_string(sel.sequences.size()) +
                     " sequences (" + (list.empty() ? " none" : list) +
                     " ); pass the sequence's folder ROOT/image/<split>/<scene>/<seq>");
  }
  return Sequence::Open(sel.root, sel.sequences[0]);
}

// Wheel angles per frame, when the recording has the optional file.
std::vector<std::optional<Eigen::Vector2d>> ReadWheelAngles(const Sequence& seq) {
  std::vector<std::optional<Eigen::Vector2d>> out(seq.size());
  const fs::path path = WheelAnglesPath(seq.paths());
  std::error_code ec;
  if (!fs::exists(path, ec)) return out;
  const std::vector<WheelAngleRecord> records = ReadWheelAnglesFile(path);
  if (records.size() != seq.size()) {
    throw FormatError(path.string(), 0, "expected one row per image (" + std::to_string(seq.size()) + "), got " +
                                            std::to_string(records.size()));
  }
  for (size_t i = 0; i < records.size(); ++i) {
    if (records[i].frame_name != seq.frames()[i].name) {
      throw FormatError(path.string(), 0, "row " + std::to_string(i + 1) + " is frame '" + records[i].frame_name +
                                              "', expected '" + seq.frames()[i].name + "' (same order as the images)");
    }
    out[i] = Eigen::Vector2d(records[i].left_rad, records[i].right_rad);
  }
  return out;
}

YAML::Node OdomCameraProvenance(const CalibOdomCameraOptions& options, const CalibOdomCameraResult& r) {
  YAML::Node e(YAML::NodeType::Map);
  e["tool"] = std::string("org ") + kVersion + " calib odom-camera";
  e["date"] = IsoTimestampUtc();
  YAML::Node in(YAML::NodeType::Map);
  in["sequence"] = options.sequence.string();
  in["target"] = options.target.string();
  in["frames"] = static_cast<int>(r.frames);
  in["frames_with_target"] = static_cast<int>(r.frames_with_target);
  in["motion_pairs"] = static_cast<int>(r.selection.pairs.size());
  in["motion_pairs_inliers"] = r.initial.num_inliers;
  e["inputs"] = in;
  e["camera_height_source"] = r.height_source;
  e["camera_height_m"] = DoubleNode(r.refined.base_from_camera.translation.z());
  e["ground"] = r.cross_check ? "kept (measured by org calib ground), cross-checked against T_base_camera"
                              : "derived from T_base_camera (the floor is the base's z = 0 plane)";
  const OdomCameraRefinementResult& f = r.refined;
  YAML::Node res(YAML::NodeType::Map);
  res["yaw_deg"] = DoubleNode(f.angles.yaw * kRadToDeg);
  res["pitch_deg"] = DoubleNode(f.angles.pitch * kRadToDeg);
  res["roll_deg"] = DoubleNode(f.angles.roll * kRadToDeg);
  res["sigma_yaw_pitch_roll_deg"] = DoublesNode({f.sigma_angles_deg(0), f.sigma_angles_deg(1), f.sigma_angles_deg(2)});
  res["sigma_xy_m"] = DoublesNode({f.sigma_xy_m(0), f.sigma_xy_m(1)});
  if (f.wheels) res["sigma_wheels_m"] = DoublesNode({f.sigma_wheels_m(0), f.sigma_wheels_m(1), f.sigma_wheels_m(2)});
  res["reprojection_rms_px"] = DoubleNode(f.reprojection_rms_px);
  res["corners"] = f.num_corners;
  res["odometry_rms_translation_m"] = DoubleNode(f.odometry_rms_translation_m);
  res["odometry_rms_rotation_deg"] = DoubleNode(f.odometry_rms_rotation_deg);
  // The factors on the assumed sigmas the residuals showed: corners, odometry along, across, rotation.
  res["noise_scale"] = DoublesNode({f.noise_scale.corners, f.noise_scale.along, f.noise_scale.across, f.noise_scale.rotation});
  res["closed_form_rms_axis_deg"] = DoubleNode(r.initial.rms_axis_deg);
  res["closed_form_rms_translation_m"] = DoubleNode(r.initial.rms_translation_m);
  e["results"] = res;
  if (!r.warnings.empty()) e["warnings"] = StringList(r.warnings);
  return e;
}

std::string OdomCameraSummary(const CalibOdomCameraResult& r) {
  const OdomCameraRefinementResult& f = r.refined;
  const Eigen::Vector3d& t = f.base_from_camera.translation;
  std::ostringstream s;
  s << "odom-camera: " << r.frames << " frames, " << r.frames_with_target << " with the target; "
    << r.selection.Summary(r.frames) << "\n";
  s << "  closed form (" << r.initial.num_inliers << " inlier pairs): rotation-axis rms " << FormatFixed(r.initial.rms_axis_deg, 3)
    << " deg, translation rms " << FormatFixed(r.initial.rms_translation_m * 1000, 2) << " mm\n";
  s << "  refined over " << f.frames_used.size() << " frames, " << f.num_corners << " corners: reprojection rms "
    << FormatFixed(f.reprojection_rms_px, 3) << " px; odometry residual per step " << FormatFixed(f.odometry_rms_translation_m * 1000, 2)
    << " mm, " << FormatFixed(f.odometry_rms_rotation_deg, 3) << " deg\n";
  s << "  noise seen in the residuals (" << f.noise_rounds << " rounds), times the assumed sigma: corners "
    << FormatFixed(f.noise_scale.corners, 2) << ", odometry along " << FormatFixed(f.noise_scale.along, 2) << ", across "
    << FormatFixed(f.noise_scale.across, 2) << ", rotation " << FormatFixed(f.noise_scale.rotation, 2) << "\n";
  s << "  T_base_camera: yaw " << FormatFixed(f.angles.yaw * kRadToDeg, 3) << " +- " << FormatFixed(f.sigma_angles_deg(0), 3)
    << " deg, pitch " << FormatFixed(f.angles.pitch * kRadToDeg, 3) << " +- " << FormatFixed(f.sigma_angles_deg(1), 3) << " deg, roll "
    << FormatFixed(f.angles.roll * kRadToDeg, 3) << " +- " << FormatFixed(f.sigma_angles_deg(2), 3) << " deg\n";
  s << "                 x " << FormatFixed(t.x(), 4) << " +- " << FormatFixed(f.sigma_xy_m(0), 4) << " m, y " << FormatFixed(t.y(), 4) << " +- "
    << FormatFixed(f.sigma_xy_m(1), 4) << " m, z " << FormatFixed(t.z(), 4) << " m (not observable from planar motion: "
    << r.height_source << ")\n";
  if (f.wheels) {
    s << "  wheels: radius left " << FormatFixed(f.wheels->wheel_radius_left * 1000, 3) << " +- " << FormatFixed(f.sigma_wheels_m(0) * 1000, 3)
      << " mm, right " << FormatFixed(f.wheels->wheel_radius_right * 1000, 3) << " +- " << FormatFixed(f.sigma_wheels_m(1) * 1000, 3)
      << " mm, base " << FormatFixed(f.wheels->wheel_base * 1000, 2) << " +- " << FormatFixed(f.sigma_wheels_m(2) * 1000, 2) << " mm\n";
  }
  if (r.cross_check) s << "  " << r.cross_check->message << "\n";
  for (const std::string& w : r.warnings) s << "  warning: " << w << "\n";
  return s.str();
}

fs::path DefaultReportDir(const fs::path& calibration, const fs::path& given, const std::string& name) {
  if (!given.empty()) return given;
  const fs::path parent = calibration.parent_path();
  return (parent.empty() ? fs::path(".") : parent) / name;
}

// The provenance entry `org calib ground` left, or an undefined node.
YAML::Node GroundProvenance(const CalibrationBundle& bundle) {
  if (!GroundWasMeasured(bundle)) return YAML::Node();
  return bundle.document["provenance"]["ground"];
}

// True when `org calib ground` measured d from the pairs' odometry (not a
// given --camera-height).
bool GroundDistanceWasMeasured(const CalibrationBundle& bundle) {
  const YAML::Node prov = GroundProvenance(bundle);
  if (!prov.IsDefined() || !prov.IsMap()) return false;
  const YAML::Node results = prov["results"];
  if (!results.IsDefined() || !results.IsMap()) return false;
  const YAML::Node from_motion = results["distance_from_motion"];
  try {
    return from_motion.IsDefined() && from_motion.as<bool>();
  } catch (const YAML::Exception&) {
    return false;
  }
}

// The camera height for odom-camera and where it comes from (result's
// height_source and warnings); throws when there is none.
double CameraHeightFor(const CalibOdomCameraOptions& options, const CalibrationBundle& bundle,
                       CalibOdomCameraResult* result) {
  if (options.camera_height) {
    result->height_source = "from --camera-height (assumed, e.g. a tape measure)";
    return *options.camera_height;
  }
  if (!bundle.has_ground) {
    throw FormatError(options.calibration.string(), "ground",
                      "section missing: calib odom-camera needs the camera height, which planar motion cannot "
                      "observe: pass --camera-height (m, e.g. from a tape measure), or run `org calib ground` "
                      "first (it writes ground.distance)");
  }
  const double height = bundle.ground.distance;
  if (GroundDistanceWasMeasured(bundle)) {
    result->height_source = "from the bundle's ground.distance, measured by org calib ground";
  } else if (GroundWasMeasured(bundle)) {
    result->height_source = "from the bundle's ground.distance, which org calib ground was given (--camera-height), "
                            "not measured";
  } else {
    result->height_source = "from the bundle's ground.distance, NOT measured by org calib ground";
    result->warnings.push_back("the camera height " + FormatFixed(height, 3) +
                               " m is the bundle's ground.distance, which org calib ground did not measure; run it or "
                               "pass --camera-height");
  }
  return height;
}

}  // namespace

bool CalibOdomCameraOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (sequence.empty()) return fail("the recording (SEQUENCE) is required");
  if (calibration.empty()) return fail("--calib calibration.yaml is required");
  if (target.empty()) return fail("--target target.yaml is required");
  if (camera_height && !(*camera_height > 0 && *camera_height < 10)) return fail("--camera-height must be in (0, 10) m");
  if (min_corners < 4) return fail("min_corners must be >= 4");
  if (!(max_pnp_rms_px > 0)) return fail("max_pnp_rms_px must be > 0");
  if (!(max_wheel_base_sigma > 0)) return fail("max_wheel_base_sigma must be > 0");
  return pairs.Check(why) && init.Check(why) && refine.Check(why) && aprilgrid.Check(why) && checkerboard.Check(why) &&
         cross_check.Check(why);
}

bool CalibGroundOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (pairs.empty()) return fail("the pairs file (PAIRS.yaml) is required");
  if (calibration.empty()) return fail("--calib calibration.yaml is required");
  if (camera_height && !(*camera_height > 0 && *camera_height < 10)) return fail("--camera-height must be in (0, 10) m");
  return solver.Check(why) && cross_check.Check(why);
}

CalibOdomCameraResult RunCalibOdomCameraImpl(const CalibOdomCameraOptions& options, const TargetViewSource& given_source) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("calib odom-camera: " + why);
  CalibrationBundle bundle = CalibrationBundle::ReadPartial(options.calibration);
  CalibOdomCameraResult result;
  // Camera height: not observable from planar motion; decided before the
  // (long) target detection so that a missing one fails at once.
  const double height = CameraHeightFor(options, bundle, &result);
  const Sequence seq = OpenOneSequence(options.sequence);
  result.frames = seq.size();

  TargetViewSource source = given_source;
  if (!source) source = MakeDetectorSource(CalibrationTarget::Read(options.target), options);
  const auto wheel_angles = ReadWheelAngles(seq);

  // Per-frame target poses.
  std::vector<RigFrame> frames(seq.size());
  std::map<std::string, int> frame_drops;
  {
    ProgressOptions po;
    po.quiet = options.quiet;
    Progress progress("odom-camera: detecting the target", seq.size(), po);
    for (size_t i = 0; i < seq.size(); ++i) {
      RigFrame& f = frames[i];
      f.name = seq.frames()[i].name;
      f.odom_from_base = seq.frames()[i].odometry.odom_from_base;
      f.wheel_angles = wheel_angles[i];
      TargetView view = source(i, seq);
      progress.Add(1);
      if (static_cast<int>(view.size()) < options.min_corners) {
        ++frame_drops["frames with fewer than " + std::to_string(options.min_corners) + " target corners"];
        continue;
      }
      const std::optional<Rigid3> pose = EstimateCameraFromTarget(bundle.camera, view);
      if (!pose) {
        ++frame_drops["frames where PnP failed"];
        continue;
      }
      const double rms = ViewReprojectionRms(bundle.camera, view, *pose);
      if (rms > options.max_pnp_rms_px) {
        ++frame_drops["frames with PnP rms above " + FormatFixed(options.max_pnp_rms_px, 1) + " px"];
        continue;
      }
      f.cam_from_target = pose;
      f.pnp_rms_px = rms;
      f.view = std::move(view);
      ++result.frames_with_target;
    }
  }
  for (const auto& [what, count] : frame_drops) Log().info("odom-camera: {} {}", count, what);
  if (result.frames_with_target < 10) {
    throw Error("calib odom-camera: the target was found in only " + std::to_string(result.frames_with_target) + " of " +
                std::to_string(seq.size()) + " frames of " + seq.id().ToString() + " (need >= 10); check target.yaml and the recording");
  }

  result.selection = SelectMotionPairs(frames, options.pairs);
  for (const auto& [what, count] : frame_drops) result.selection.dropped[what] += count;
  result.selection.dropped.erase("frames without a target pose");
  Log().info("odom-camera: {}", result.selection.Summary(frames.size()));
  result.initial = SolvePlanarHandEye(result.selection.pairs, height, options.init);
  result.refined = RefineOdomCamera(bundle.camera, frames, result.initial, bundle.odometry, options.refine);
  for (const std::string& w : result.initial.warnings) result.warnings.push_back(w);
  for (const std::string& w : result.refined.warnings) result.warnings.push_back(w);
  if (result.refined.covariance_ok && (result.refined.sigma_angles_deg.maxCoeff() > 0.5 || result.refined.sigma_xy_m.maxCoeff() > 0.02)) {
    result.warnings.push_back("the motion determines the extrinsic poorly (sigma up to " +
                              FormatFixed(result.refined.sigma_angles_deg.maxCoeff(), 2) + " deg, " +
                              FormatFixed(result.refined.sigma_xy_m.maxCoeff() * 1000, 1) + " mm): drive longer, turn both ways");
  }
  if (result.refined.wheels && result.refined.covariance_ok) {
    const double rel = result.refined.sigma_wheels_m(2) / result.refined.wheels->wheel_base;
    if (rel > options.max_wheel_base_sigma) {
      result.warnings.push_back("the drive pins the wheel base only to +-" + FormatFixed(100 * rel, 2) +
                                " % (1 sigma): spin in place a few whole turns during the recording");
    }
  }

  // The bundle.
  bundle.base_from_camera = result.refined.base_from_camera;
  bundle.has_extrinsics = true;
  if (result.refined.wheels) bundle.odometry = result.refined.wheels;
  if (GroundWasMeasured(bundle) && bundle.has_ground) {
    result.cross_check = CrossCheckGround(bundle.ground, bundle.base_from_camera, options.cross_check);
    if (!result.cross_check->ok) result.warnings.push_back(result.cross_check->message);
  } else {
    bundle.ground = GroundPlaneFromExtrinsics(bundle.base_from_camera);
    bundle.has_ground = true;
  }
  bundle.AddProvenance("odom_camera", OdomCameraProvenance(options, result));
  result.summary = OdomCameraSummary(result);

  if (!options.dry_run) {
    bundle.Write(options.calibration);
    result.files_written.push_back(options.calibration);
    const fs::path report = DefaultReportDir(options.calibration, options.report_dir, "odom_camera_report");
    std::vector<Rigid3> odometry;
    for (size_t i : result.refined.frames_used) odometry.push_back(frames[i].odom_from_base);
    const cv::Mat plot = DrawDrivePlot(odometry, result.refined.odom_from_base, result.refined.base_from_camera,
                                       result.refined.odom_from_target);
    WriteImageAtomic(report / "drive_top_view.png", plot);
    result.files_written.push_back(report / "drive_top_view.png");
    WriteFileAtomic(report / "summary.txt", result.summary);
    result.files_written.push_back(report / "summary.txt");
  }
  return result;
}

CalibGroundResult RunCalibGroundImpl(const CalibGroundOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("calib ground: " + why);
  CalibrationBundle bundle = CalibrationBundle::ReadPartial(options.calibration);
  const GroundPairs pairs = GroundPairs::Read(options.pairs);

  GroundFromPairsInput input;
  input.camera = bundle.camera;
  input.pairs = pairs.pairs;
  CalibGroundResult result;
  const bool poses = pairs.pose_a && pairs.pose_b;
  if (poses && bundle.has_extrinsics) {
    // RelativeCameraMotion(t, s, X) = cam_s_from_cam_t: here t = a, s = b.
    input.cam_b_from_cam_a = RelativeCameraMotion(*pairs.pose_a, *pairs.pose_b, bundle.base_from_camera);
  } else if (poses && !options.camera_height) {
    throw FormatError(options.calibration.string(), "T_base_camera",
                      "section missing: calib ground needs it to turn the pairs' robot poses into the camera's "
                      "motion (which measures d); run `org calib odom-camera` first, or pass --camera-height (m) "
                      "to fit the normal without the poses");
  } else if (poses) {
    result.notes.push_back("the pairs' robot poses are not used: the bundle has no T_base_camera yet (run `org calib "
                           "odom-camera`, then `org calib ground` again to measure d)");
  }
  if (options.camera_height) input.known_distance = options.camera_height;
  try {
    result.estimate = EstimateGroundFromPairs(input, options.solver);
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    throw Error(options.pairs.string() + ": " + e.what());
  }
  const GroundFromPairsResult& g = result.estimate;
  if (bundle.has_extrinsics) result.cross_check = CrossCheckGround(g.ground, bundle.base_from_camera, options.cross_check);

  std::ostringstream s;
  s << "ground: " << g.inlier.size() << " pairs (" << g.num_inliers << " inliers), " << g.selection << "\n";
  s << "  normal (" << FormatFixed(g.ground.normal.x(), 5) << ", " << FormatFixed(g.ground.normal.y(), 5) << ", " << FormatFixed(g.ground.normal.z(), 5)
    << ") +- " << (g.normal_sigma_deg >= 0 ? FormatFixed(g.normal_sigma_deg, 3) + " deg" : std::string("n/a")) << ", d "
    << FormatFixed(g.ground.distance, 4) << " m +- "
    << (g.distance_sigma_m >= 0 ? FormatFixed(g.distance_sigma_m * 1000, 2) + " mm" : std::string("n/a"))
    << (g.distance_from_motion ? " (from the odometry's translation)" : " (given, not measured)") << "\n";
  if (g.pixel_sigma_px >= 0) {
    s << "  sigmas from the residuals: pixel noise " << FormatFixed(g.pixel_sigma_px, 3) << " px per marked coordinate ("
      << g.sigma_dof << " degrees of freedom); the odometry's motion is taken as exact\n";
  }
  s << "  transfer error rms " << FormatFixed(g.rms_px, 3) << " px; per pair:";
  for (size_t i = 0; i < g.residual_px.size(); ++i) s << " " << FormatFixed(g.residual_px[i], 2) << (g.inlier[i] ? "" : "(out)");
  s << "\n";
  s << "  " << (result.cross_check ? result.cross_check->message : std::string("no T_base_camera yet: not cross-checked"))
    << "\n";
  for (const std::string& n : result.notes) s << "  note: " << n << "\n";
  for (const std::string& w : g.warnings) s << "  warning: " << w << "\n";
  result.summary = s.str();

  YAML::Node e(YAML::NodeType::Map);
  e["tool"] = std::string("org ") + kVersion + " calib ground";
  e["date"] = IsoTimestampUtc();
  YAML::Node in(YAML::NodeType::Map);
  in["pairs_file"] = options.pairs.string();
  in["image_a"] = pairs.image_a.string();
  in["image_b"] = pairs.image_b.string();
  in["pairs"] = static_cast<int>(pairs.pairs.size());
  in["poses"] = poses;
  in["poses_used"] = input.cam_b_from_cam_a.has_value();
  if (options.camera_height) in["camera_height_m"] = DoubleNode(*options.camera_height);
  e["inputs"] = in;
  YAML::Node res(YAML::NodeType::Map);
  std::vector<double> residuals(g.residual_px.begin(), g.residual_px.end());
  res["residual_px"] = DoublesNode(residuals);
  res["rms_px"] = DoubleNode(g.rms_px);
  res["inliers"] = g.num_inliers;
  res["normal_sigma_deg"] = DoubleNode(g.normal_sigma_deg);
  res["distance_sigma_m"] = DoubleNode(g.distance_sigma_m);
  res["pixel_sigma_px"] = DoubleNode(g.pixel_sigma_px);
  res["sigma_dof"] = g.sigma_dof;
  res["distance_from_motion"] = g.distance_from_motion;
  res["selection"] = g.selection;
  if (result.cross_check) {
    res["cross_check_angle_deg"] = DoubleNode(result.cross_check->angle_deg);
    res["cross_check_distance_m"] = DoubleNode(result.cross_check->distance_diff_m);
  }
  e["results"] = res;
  std::vector<std::string> warnings = g.warnings;
  if (result.cross_check && !result.cross_check->ok) warnings.push_back(result.cross_check->message);
  if (!warnings.empty()) e["warnings"] = StringList(warnings);
  bundle.ground = g.ground;
  bundle.has_ground = true;
  bundle.AddProvenance("ground", e);

  if (!options.dry_run) {
    bundle.Write(options.calibration);
    result.files_written.push_back(options.calibration);
    const fs::path report = DefaultReportDir(options.calibration, options.report_dir, "ground_report");
    auto read = [](const fs::path& p) {
      std::error_code ec;
      return fs::exists(p, ec) ? cv::imread(p.string(), cv::IMREAD_COLOR) : cv::Mat();
    };
    const cv::Mat picture = DrawGroundPairs(read(pairs.image_a), read(pairs.image_b), bundle.camera, pairs.pairs,
                                            g.homography, g.inlier, g.residual_px);
    WriteImageAtomic(report / "ground_pairs.png", picture);
    result.files_written.push_back(report / "ground_pairs.png");
  }
  return result;
}

}  // namespace org::calib
