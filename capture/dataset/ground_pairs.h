#pragma once

// Ground point pairs (`ground_pairs.yaml`, formats.md s.6): the same floor
// points marked by a person in two images taken at two robot poses. Written
// by `org annotate ground-pairs`, read by `org calib ground`.
//
//   format: org-ground-pairs/1
//   sequence: path/to/sequence/root     # optional
//   image_a: .../x_0000001_image.png
//   image_b: .../x_0000009_image.png
//   pose_a: [x, y, z, qx, qy, qz, qw]   # odom_from_base at image_a (optional)
//   pose_b: [x, y, z, qx, qy, qz, qw]   # (both or neither)
//   pairs:                              # pixels (formats.md s.1), image_a then image_b
//     - [ua, va, ub, vb]
//
// Relative paths are relative to the folder of the file: Read() resolves
// them (the struct holds usable paths); Write() writes paths below the
// file's folder relative to it, and others as given.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/rigid3.h"

namespace org {

inline constexpr const char* kGroundPairsFormat = "org-ground-pairs/1";

struct GroundPointPair {
  Eigen::Vector2d pixel_a = Eigen::Vector2d::Zero();  // in image_a (distorted pixels, as marked)
  Eigen::Vector2d pixel_b = Eigen::Vector2d::Zero();  // in image_b
};

struct GroundPairs {
  std::optional<std::filesystem::path> sequence;
  std::filesystem::path image_a;
  std::filesystem::path image_b;
  std::optional<Rigid3> pose_a;  // odom_from_base at image_a
  std::optional<Rigid3> pose_b;  // odom_from_base at image_b
  std::vector<GroundPointPair> pairs;

  // Reads and validates (format version, finite numbers, unit quaternions,
  // 4 numbers per pair, both poses or neither); FormatError naming file,
  // line and key. Relative paths come back resolved against the file's folder.
  static GroundPairs Read(const std::filesystem::path& path);
  // Writes atomically; an invalid value (non-finite pixel, non-unit
  // quaternion) throws org::Error before anything is written.
  void Write(const std::filesystem::path& path) const;
  // The YAML text Write() would write for a file at `path`.
  std::string ToYaml(const std::filesystem::path& path) const;
};

}  // namespace org
