#include "calib/bundle_report.h"

#include <cmath>
#include <sstream>
#include <vector>

#include "calib/ground_cross_check.h"
#include "calib/planar_hand_eye.h"
#include "core/fixed_format.h"

namespace org::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// node[key] when node is a map holding key, else an undefined node (yaml-cpp
// throws on operator[] of scalars).
YAML::Node Child(const YAML::Node& node, const std::string& key) {
  if (!node.IsDefined() || !node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node c = node[key];
  return c.IsDefined() && !c.IsNull() ? c : YAML::Node(YAML::NodeType::Undefined);
}

std::string Text(const YAML::Node& node, const std::string& fallback = "?") {
  if (!node.IsDefined()) return fallback;
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node;
  return e.c_str();
}

double Number(const YAML::Node& node, double fallback = -1) {
  try {
    return node.IsDefined() && node.IsScalar() ? node.as<double>() : fallback;
  } catch (const YAML::Exception&) {
    return fallback;
  }
}

std::vector<double> Numbers(const YAML::Node& node) {
  std::vector<double> out;
  if (!node.IsDefined() || !node.IsSequence()) return out;
  for (const YAML::Node& n : node) out.push_back(Number(n, NAN));
  return out;
}

std::string Sigma(double value, double scale, int decimals, const std::string& unit) {
  return value >= 0 ? "+- " + FormatFixed(value * scale, decimals) + " " + unit : "(sigma unknown)";
}

void MeasuredBy(std::ostringstream& s, const YAML::Node& entry, const std::string& inputs) {
  s << "  measured by: " << Text(Child(entry, "tool")) << ", " << Text(Child(entry, "date"), "date unknown") << "\n";
  if (!inputs.empty()) s << "    inputs: " << inputs << "\n";
  const YAML::Node warnings = Child(entry, "warnings");
  if (warnings.IsDefined() && warnings.IsSequence()) {
    for (const YAML::Node& w : warnings) s << "    warning then: " << Text(w) << "\n";
  }
}

void NoProvenance(std::ostringstream& s, const std::string& tool) {
  s << "  measured by: no provenance entry (written by hand, by the simulator or by another tool; " << tool
    << " records one)\n";
}

void DescribeCamera(std::ostringstream& s, const CalibrationBundle& b, const YAML::Node& prov) {
  const CameraModel& c = b.camera;
  const YAML::Node entry = Child(prov, "intrinsics");
  const YAML::Node sig = Child(entry, "sigma");
  auto value = [&](const std::string& name, double v) {
    const double sv = Number(Child(sig, name));
    s << " " << name << " " << FormatFixed(v, 3) << (sv >= 0 ? " +- " + FormatFixed(sv, 3) : "");
  };
  s << "camera: " << CameraModelTypeToString(c.type) << " " << c.width << "x" << c.height << "\n   ";
  value("fx", c.fx);
  value("fy", c.fy);
  value("cx", c.cx);
  value("cy", c.cy);
  s << " px\n    distortion [";
  for (size_t i = 0; i < c.distortion.size(); ++i) s << (i ? ", " : "") << FormatFixed(c.distortion[i], 6);
  s << "]\n";
  if (!entry.IsDefined()) {
    NoProvenance(s, "org calib intrinsics");
    return;
  }
  std::string inputs = Text(Child(entry, "input")) + ", target " + Text(Child(entry, "target")) + ", " +
                       Text(Child(entry, "views_used")) + " views, " + Text(Child(entry, "corners_used")) +
                       " corners, reprojection rms " + FormatFixed(Number(Child(entry, "rms_px")), 3) + " px";
  MeasuredBy(s, entry, inputs);
  if (!sig.IsDefined()) s << "    sigma: not recorded (the covariance was not available)\n";
}

void DescribeExtrinsics(std::ostringstream& s, const CalibrationBundle& b, const YAML::Node& prov) {
  if (!b.has_extrinsics) {
    s << "T_base_camera: missing - " << BundleSectionHelp(BundleSection::kExtrinsics) << "\n";
    return;
  }
  const MountAngles a = MountAnglesOf(b.base_from_camera.RotationMatrix());
  const Eigen::Vector3d& t = b.base_from_camera.translation;
  const YAML::Node entry = Child(prov, "odom_camera");
  const YAML::Node res = Child(entry, "results");
  const std::vector<double> sa = Numbers(Child(res, "sigma_yaw_pitch_roll_deg"));
  const std::vector<double> sxy = Numbers(Child(res, "sigma_xy_m"));
  auto angle_sigma = [&](size_t i) { return sa.size() == 3 ? Sigma(sa[i], 1.0, 3, "deg") : std::string("(sigma unknown)"); };
  auto xy_sigma = [&](size_t i) { return sxy.size() == 2 ? Sigma(sxy[i], 1000.0, 1, "mm") : std::string("(sigma unknown)"); };
  s << "T_base_camera (camera on the robot; mount angles as calib/planar_hand_eye.h):\n";
  s << "    yaw " << FormatFixed(a.yaw * kRadToDeg, 3) << " deg " << angle_sigma(0) << ", pitch "
    << FormatFixed(a.pitch * kRadToDeg, 3) << " deg " << angle_sigma(1) << ", roll " << FormatFixed(a.roll * kRadToDeg, 3)
    << " deg " << angle_sigma(2) << "\n";
  s << "    x " << FormatFixed(t.x(), 4) << " m " << xy_sigma(0) << ", y " << FormatFixed(t.y(), 4) << " m " << xy_sigma(1)
    << ", z (height) " << FormatFixed(t.z(), 4) << " m\n";
  if (!entry.IsDefined()) {
    NoProvenance(s, "org calib odom-camera");
    s << "  assumed: all of it, as far as this file tells\n";
    return;
  }
  const YAML::Node in = Child(entry, "inputs");
  MeasuredBy(s, entry, Text(Child(in, "sequence")) + ", target " + Text(Child(in, "target")) + ", " +
                           Text(Child(in, "frames_with_target")) + " of " + Text(Child(in, "frames")) +
                           " frames with the target, reprojection rms " +
                           FormatFixed(Number(Child(res, "reprojection_rms_px")), 3) + " px");
  s << "  assumed: z (camera height) is not observable from planar motion: it is "
    << Text(Child(entry, "camera_height_source"), "of unknown source") << "\n";
}

void DescribeGround(std::ostringstream& s, const CalibrationBundle& b, const YAML::Node& prov) {
  if (!b.has_ground) {
    s << "ground: missing - " << BundleSectionHelp(BundleSection::kGround) << "\n";
    return;
  }
  const GroundPlane& g = b.ground;
  const YAML::Node entry = Child(prov, "ground");
  const YAML::Node res = Child(entry, "results");
  s << "ground (n . X + d = 0 in the camera frame):\n    normal (" << FormatFixed(g.normal.x(), 5) << ", "
    << FormatFixed(g.normal.y(), 5) << ", " << FormatFixed(g.normal.z(), 5) << ") "
    << Sigma(Number(Child(res, "normal_sigma_deg")), 1.0, 3, "deg") << ", d " << FormatFixed(g.distance, 4) << " m ";
  const bool from_motion = Text(Child(res, "distance_from_motion"), "false") == "true";
  if (entry.IsDefined()) {
    s << (from_motion ? Sigma(Number(Child(res, "distance_sigma_m")), 1000.0, 2, "mm") : std::string("(given, no sigma)"))
      << "\n";
    const YAML::Node in = Child(entry, "inputs");
    MeasuredBy(s, entry, Text(Child(in, "pairs_file")) + ", " + Text(Child(in, "pairs")) + " point pairs (" +
                             Text(Child(in, "image_a")) + ", " + Text(Child(in, "image_b")) + "), transfer rms " +
                             FormatFixed(Number(Child(res, "rms_px")), 3) + " px");
    if (!from_motion) {
      s << "  assumed: d = " << FormatFixed(g.distance, 4)
        << " m was given (--camera-height, e.g. a tape measure), not measured: rerun `org calib ground` on pairs with "
           "poses once T_base_camera exists\n";
      s << "  assumed: the normal was chosen among the homography's decompositions by the prior that the camera looks "
           "ahead (" << Text(Child(res, "selection"), "no record") << ")\n";
    }
    return;
  }
  s << "(sigma unknown)\n";
  const YAML::Node odom = Child(prov, "odom_camera");
  if (odom.IsDefined()) {
    s << "  measured by: nobody: " << Text(Child(odom, "ground"), "derived from T_base_camera") << ", by "
      << Text(Child(odom, "tool")) << ", " << Text(Child(odom, "date"), "date unknown") << "\n";
    s << "  assumed: the floor is the base's z = 0 plane seen through T_base_camera; d is its assumed height: run "
         "`org calib ground` to measure the plane\n";
  } else {
    NoProvenance(s, "org calib ground");
  }
}

void DescribeOdometry(std::ostringstream& s, const CalibrationBundle& b, const YAML::Node& prov) {
  if (!b.odometry) {
    s << "odometry: missing (optional) - " << BundleSectionHelp(BundleSection::kOdometry)
      << "; tools assume the nominal wheels then\n";
    return;
  }
  const WheelOdometryParams& w = *b.odometry;
  const YAML::Node entry = Child(prov, "odom_camera");
  const std::vector<double> sw = Numbers(Child(Child(entry, "results"), "sigma_wheels_m"));
  auto sig = [&](size_t i) { return sw.size() == 3 ? " " + Sigma(sw[i], 1000.0, 3, "mm") : std::string(" (sigma unknown)"); };
  s << "odometry: wheel radius left " << FormatFixed(w.wheel_radius_left * 1000, 3) << " mm" << sig(0) << ", right "
    << FormatFixed(w.wheel_radius_right * 1000, 3) << " mm" << sig(1) << ", base " << FormatFixed(w.wheel_base * 1000, 2)
    << " mm" << sig(2) << "\n";
  if (sw.size() == 3) {
    s << "  measured by: " << Text(Child(entry, "tool")) << ", " << Text(Child(entry, "date"), "date unknown")
      << " (with T_base_camera)\n";
  } else {
    s << "  assumed: no record of a calibration (nominal values, or written by hand or by the simulator)\n";
  }
}

}  // namespace

std::string DescribeBundle(const CalibrationBundle& bundle, const std::filesystem::path& path) {
  std::ostringstream s;
  const YAML::Node prov = Child(bundle.document, "provenance");
  s << "calibration bundle " << path.string() << " (" << kCalibrationFormat << ")\n";
  DescribeCamera(s, bundle, prov);
  DescribeExtrinsics(s, bundle, prov);
  DescribeGround(s, bundle, prov);
  DescribeOdometry(s, bundle, prov);
  if (bundle.has_extrinsics && bundle.has_ground) {
    const GroundCrossCheck c = CrossCheckGround(bundle.ground, bundle.base_from_camera, GroundCrossCheckOptions());
    s << "T_base_camera against ground: " << c.message << "\n";
  }
  std::vector<std::string> missing;
  for (BundleSection sec : {BundleSection::kExtrinsics, BundleSection::kGround}) {
    if (!bundle.Has(sec)) missing.push_back(BundleSectionKey(sec));
  }
  if (missing.empty()) {
    s << "complete: org detect, eval and train can use it; `org calib check ROOT` tests it against recordings\n";
  } else {
    s << "incomplete: missing";
    for (const std::string& m : missing) s << " " << m;
    s << " (org detect, eval and train need both)\n";
  }
  return s.str();
}

std::string RunCalibShowImpl(const std::filesystem::path& path) {
  return DescribeBundle(CalibrationBundle::ReadPartial(path), path);
}

}  // namespace org::calib
