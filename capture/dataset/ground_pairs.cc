#include "capture/dataset/ground_pairs.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/yaml_fields.h"

namespace org {
namespace fs = std::filesystem;
namespace {

fs::path ResolveAgainst(const fs::path& folder, const std::string& text) {
  const fs::path p(text);
  if (p.is_absolute() || folder.empty()) return p;
  return (folder / p).lexically_normal();
}

// The path as written into a file in `folder`: relative to `folder` when
// the path was relative (to the working directory) or shares a folder other
// than "/" with `folder` (so files read and written again stay relative);
// absolute otherwise.
std::string PathForFile(const fs::path& p, const fs::path& folder) {
  const fs::path abs_folder = fs::absolute(folder).lexically_normal();
  const fs::path abs = fs::absolute(p).lexically_normal();
  const fs::path rel = abs.lexically_relative(abs_folder);
  if (rel.empty()) return abs.generic_string();
  auto a = abs.begin();
  auto b = abs_folder.begin();
  int common = 0;
  for (; a != abs.end() && b != abs_folder.end() && *a == *b; ++a, ++b) {
    if (!a->empty() && *a != abs.root_path()) ++common;
  }
  if (p.is_relative() || common > 0) return rel.generic_string();
  return abs.generic_string();
}

Rigid3 ReadPose(const YamlFields& f, const std::string& key) {
  const std::vector<double> v = f.RequiredDoubles(key, 7);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
    f.Fail(key, "expected [x, y, z, qx, qy, qz, qw] with a unit quaternion, |q| = " + FormatDouble(q.norm()));
  }
  return Rigid3(q, Eigen::Vector3d(v[0], v[1], v[2]));
}

YAML::Node PoseNode(const Rigid3& pose) {
  const Eigen::Quaterniond& q = pose.rotation;
  const Eigen::Vector3d& t = pose.translation;
  return DoublesNode({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}

void CheckPose(const Rigid3& pose, const std::string& key) {
  ORG_CHECK(pose.translation.allFinite() && pose.rotation.coeffs().allFinite()) << key << " is not finite";
  ORG_CHECK(std::abs(pose.rotation.norm() - 1.0) <= kQuaternionNormTolerance) << key << " has a non-unit quaternion";
}

}  // namespace

GroundPairs GroundPairs::Read(const fs::path& path) {
  const YamlFields f = YamlFields::Load(path);
  const fs::path folder = path.parent_path();
  const std::string format = f.RequiredString("format");
  if (format != kGroundPairsFormat) {
    f.Fail("format", "unknown format version '" + format + "' (expected " + kGroundPairsFormat + ")");
  }
  GroundPairs g;
  if (f.Has("sequence")) g.sequence = ResolveAgainst(folder, f.RequiredString("sequence"));
  g.image_a = ResolveAgainst(folder, f.RequiredString("image_a"));
  g.image_b = ResolveAgainst(folder, f.RequiredString("image_b"));
  if (f.Has("pose_a") != f.Has("pose_b")) {
    f.Fail(f.Has("pose_a") ? "pose_a" : "pose_b", "expected both pose_a and pose_b, or neither");
  }
  if (f.Has("pose_a")) {
    g.pose_a = ReadPose(f, "pose_a");
    g.pose_b = ReadPose(f, "pose_b");
  }
  const YAML::Node pairs = f.Required("pairs");
  if (!pairs.IsSequence()) f.Fail("pairs", "expected a list of [ua, va, ub, vb]");
  for (size_t i = 0; i < pairs.size(); ++i) {
    const std::string key = "pairs[" + std::to_string(i) + "]";
    if (!pairs[i].IsSequence() || pairs[i].size() != 4) {
      throw FormatError(path.string(), pairs[i].Mark().line + 1, key,
                        "expected 4 numbers [ua, va, ub, vb]" +
                            (pairs[i].IsSequence() ? ", got " + std::to_string(pairs[i].size()) : std::string()));
    }
    std::vector<double> v;
    for (size_t k = 0; k < 4; ++k) {
      const YAML::Node n = pairs[i][k];
      if (!n.IsScalar()) throw FormatError(path.string(), n.Mark().line + 1, key, "expected a number");
      const std::string text = n.Scalar();
      try {
        size_t used = 0;
        const double d = std::stod(text, &used);
        if (used != text.size() || !std::isfinite(d)) throw std::invalid_argument(text);
        v.push_back(d);
      } catch (const std::exception&) {
        throw FormatError(path.string(), n.Mark().line + 1, key, "expected a finite number, got '" + text + "'");
      }
    }
    g.pairs.push_back(GroundPointPair{Eigen::Vector2d(v[0], v[1]), Eigen::Vector2d(v[2], v[3])});
  }
  return g;
}

std::string GroundPairs::ToYaml(const fs::path& path) const {
  ORG_CHECK(!image_a.empty() && !image_b.empty()) << "ground pairs need image_a and image_b";
  ORG_CHECK(pose_a.has_value() == pose_b.has_value()) << "ground pairs need both poses or neither";
  if (pose_a) CheckPose(*pose_a, "pose_a");
  if (pose_b) CheckPose(*pose_b, "pose_b");
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kGroundPairsFormat;
  if (sequence) out << YAML::Key << "sequence" << YAML::Value << PathForFile(*sequence, folder);
  out << YAML::Key << "image_a" << YAML::Value << PathForFile(image_a, folder);
  out << YAML::Key << "image_b" << YAML::Value << PathForFile(image_b, folder);
  if (pose_a) out << YAML::Key << "pose_a" << YAML::Value << PoseNode(*pose_a);
  if (pose_b) out << YAML::Key << "pose_b" << YAML::Value << PoseNode(*pose_b);
  out << YAML::Key << "pairs" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : pairs) {
    ORG_CHECK(p.pixel_a.allFinite() && p.pixel_b.allFinite()) << "non-finite pixel in ground pairs";
    out << DoublesNode({p.pixel_a.x(), p.pixel_a.y(), p.pixel_b.x(), p.pixel_b.y()});
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void GroundPairs::Write(const fs::path& path) const { WriteFileAtomic(path, ToYaml(path)); }

}  // namespace org
