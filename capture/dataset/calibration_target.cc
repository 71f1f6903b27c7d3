#include "capture/dataset/calibration_target.h"

#include <cmath>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/yaml_fields.h"

namespace org {
namespace {

// Integer key that must be >= min_value.
int ReadCount(const YamlFields& f, const std::string& key, int min_value) {
  const int v = f.RequiredInt(key);
  if (v < min_value) f.Fail(key, "expected an integer >= " + std::to_string(min_value) + ", got " + std::to_string(v));
  return v;
}

double ReadPositive(const YamlFields& f, const std::string& key) {
  const double v = f.RequiredDouble(key);
  if (!(v > 0)) f.Fail(key, "expected a positive number, got " + FormatDouble(v));
  return v;
}

}  // namespace

std::string TargetTypeToString(TargetType type) {
  return type == TargetType::kAprilgrid ? "aprilgrid" : "checkerboard";
}

std::string AprilgridParams::Validate() const {
  if (tag_cols < 1) return "tagCols must be >= 1";
  if (tag_rows < 1) return "tagRows must be >= 1";
  if (tag_cols * tag_rows > kTag36h11NumCodes) {
    return "tagCols x tagRows = " + std::to_string(tag_cols * tag_rows) + " tags, but tag36h11 has only " +
           std::to_string(kTag36h11NumCodes) + " ids";
  }
  if (!(tag_size > 0) || !std::isfinite(tag_size)) return "tagSize must be a positive length (m)";
  if (!(tag_spacing > 0) || !(tag_spacing <= 1.0)) return "tagSpacing must be in (0, 1] (a fraction of tagSize)";
  return "";
}

std::string CheckerboardParams::Validate() const {
  if (target_cols < 2) return "targetCols must be >= 2 (inner corners)";
  if (target_rows < 2) return "targetRows must be >= 2 (inner corners)";
  if (!(row_spacing > 0) || !std::isfinite(row_spacing)) return "rowSpacingMeters must be a positive length (m)";
  if (!(col_spacing > 0) || !std::isfinite(col_spacing)) return "colSpacingMeters must be a positive length (m)";
  return "";
}

CalibrationTarget CalibrationTarget::Aprilgrid(const AprilgridParams& params) {
  const std::string problem = params.Validate();
  if (!problem.empty()) throw Error("aprilgrid target: " + problem);
  CalibrationTarget t;
  t.type = TargetType::kAprilgrid;
  t.aprilgrid = params;
  t.grid_rows = 2 * params.tag_rows;
  t.grid_cols = 2 * params.tag_cols;
  const double s = params.tag_size;
  const double pitch = (1.0 + params.tag_spacing) * s;
  t.points.resize(static_cast<size_t>(t.grid_rows) * t.grid_cols);
  for (int r = 0; r < t.grid_rows; ++r) {
    for (int c = 0; c < t.grid_cols; ++c) {
      t.points[t.GridIndex(r, c)] = Eigen::Vector3d((c / 2) * pitch + (c % 2) * s, (r / 2) * pitch + (r % 2) * s, 0.0);
    }
  }
  return t;
}

CalibrationTarget CalibrationTarget::Checkerboard(const CheckerboardParams& params) {
  const std::string problem = params.Validate();
  if (!problem.empty()) throw Error("checkerboard target: " + problem);
  CalibrationTarget t;
  t.type = TargetType::kCheckerboard;
  t.checkerboard = params;
  t.grid_rows = params.target_rows;
  t.grid_cols = params.target_cols;
  t.points.resize(static_cast<size_t>(t.grid_rows) * t.grid_cols);
  for (int r = 0; r < t.grid_rows; ++r) {
    for (int c = 0; c < t.grid_cols; ++c) {
      t.points[t.GridIndex(r, c)] = Eigen::Vector3d(r * params.row_spacing, c * params.col_spacing, 0.0);
    }
  }
  return t;
}

CalibrationTarget CalibrationTarget::Read(const std::filesystem::path& path) {
  return Parse(ReadTextFile(path), path.string());
}

CalibrationTarget CalibrationTarget::Parse(const std::string& text, const std::string& name) {
  const YamlFields f = YamlFields::Parse(text, name);
  const std::string type = f.RequiredString("target_type");
  if (type == "aprilgrid") {
    AprilgridParams p;
    p.tag_cols = ReadCount(f, "tagCols", 1);
    p.tag_rows = ReadCount(f, "tagRows", 1);
    p.tag_size = ReadPositive(f, "tagSize");
    p.tag_spacing = ReadPositive(f, "tagSpacing");
    if (p.tag_spacing > 1.0) f.Fail("tagSpacing", "expected a fraction of tagSize in (0, 1], got " + FormatDouble(p.tag_spacing));
    if (p.tag_cols * p.tag_rows > kTag36h11NumCodes) {
      f.Fail("tagCols", "tagCols x tagRows = " + std::to_string(p.tag_cols * p.tag_rows) +
                            " tags, but tag36h11 has only " + std::to_string(kTag36h11NumCodes) + " ids");
    }
    return Aprilgrid(p);
  }
  if (type == "checkerboard") {
    CheckerboardParams p;
    p.target_cols = ReadCount(f, "targetCols", 2);
    p.target_rows = ReadCount(f, "targetRows", 2);
    p.row_spacing = ReadPositive(f, "rowSpacingMeters");
    p.col_spacing = ReadPositive(f, "colSpacingMeters");
    return Checkerboard(p);
  }
  f.Fail("target_type", "expected 'aprilgrid' or 'checkerboard', got '" + type + "'");
}

std::string CalibrationTarget::ToYaml() const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "target_type" << YAML::Value << TargetTypeToString(type);
  if (type == TargetType::kAprilgrid) {
    out << YAML::Key << "tagCols" << YAML::Value << aprilgrid.tag_cols;
    out << YAML::Key << "tagRows" << YAML::Value << aprilgrid.tag_rows;
    out << YAML::Key << "tagSize" << YAML::Value << FormatDouble(aprilgrid.tag_size);
    out << YAML::Key << "tagSpacing" << YAML::Value << FormatDouble(aprilgrid.tag_spacing);
  } else {
    out << YAML::Key << "targetCols" << YAML::Value << checkerboard.target_cols;
    out << YAML::Key << "targetRows" << YAML::Value << checkerboard.target_rows;
    out << YAML::Key << "rowSpacingMeters" << YAML::Value << FormatDouble(checkerboard.row_spacing);
    out << YAML::Key << "colSpacingMeters" << YAML::Value << FormatDouble(checkerboard.col_spacing);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void CalibrationTarget::Write(const std::filesystem::path& path) const {
  const std::string problem = type == TargetType::kAprilgrid ? aprilgrid.Validate() : checkerboard.Validate();
  if (!problem.empty()) throw Error(path.string() + ": refusing to write an invalid target: " + problem);
  WriteFileAtomic(path, ToYaml());
}

TargetRect CalibrationTarget::Extent() const {
  TargetRect r;
  if (type == TargetType::kAprilgrid) {
    const double s = aprilgrid.tag_size;
    const double g = aprilgrid.tag_spacing * s;
    r.min = Eigen::Vector2d(-g, -g);
    r.max = Eigen::Vector2d(aprilgrid.tag_cols * (s + g), aprilgrid.tag_rows * (s + g));
  } else {
    r.min = Eigen::Vector2d(-checkerboard.row_spacing, -checkerboard.col_spacing);
    r.max = Eigen::Vector2d(checkerboard.target_rows * checkerboard.row_spacing,
                            checkerboard.target_cols * checkerboard.col_spacing);
  }
  return r;
}

std::string CalibrationTarget::Describe() const {
  std::ostringstream ss;
  if (type == TargetType::kAprilgrid) {
    ss << "aprilgrid " << aprilgrid.tag_cols << "x" << aprilgrid.tag_rows << " tags (tag36h11) of "
       << FormatDouble(aprilgrid.tag_size) << " m, spacing " << FormatDouble(aprilgrid.tag_spacing);
  } else {
    ss << "checkerboard " << checkerboard.target_rows << "x" << checkerboard.target_cols << " inner corners, squares "
       << FormatDouble(checkerboard.row_spacing) << " x " << FormatDouble(checkerboard.col_spacing) << " m";
  }
  return ss.str();
}

int CalibrationTarget::NumTags() const {
  ORG_CHECK(type == TargetType::kAprilgrid) << "NumTags() of a checkerboard";
  return aprilgrid.tag_cols * aprilgrid.tag_rows;
}

int CalibrationTarget::PointIndex(int tag_id, int corner) const {
  ORG_CHECK(type == TargetType::kAprilgrid) << "PointIndex() of a checkerboard";
  ORG_CHECK(tag_id >= 0 && tag_id < NumTags()) << "tag id " << tag_id << " not on this grid";
  ORG_CHECK(corner >= 0 && corner < 4) << "corner " << corner;
  const int cols = grid_cols;
  const int base = (tag_id / aprilgrid.tag_cols) * cols * 2 + (tag_id % aprilgrid.tag_cols) * 2;
  const int offsets[4] = {0, 1, cols + 1, cols};
  return base + offsets[corner];
}

TagCorner CalibrationTarget::TagCornerOfPoint(int point_index) const {
  ORG_CHECK(type == TargetType::kAprilgrid) << "TagCornerOfPoint() of a checkerboard";
  ORG_CHECK(point_index >= 0 && point_index < NumPoints()) << "point " << point_index;
  const int r = point_index / grid_cols;
  const int c = point_index % grid_cols;
  TagCorner tc;
  tc.tag_id = (r / 2) * aprilgrid.tag_cols + c / 2;
  static constexpr int kCorner[2][2] = {{0, 1}, {3, 2}};  // [r % 2][c % 2]
  tc.corner = kCorner[r % 2][c % 2];
  return tc;
}

std::array<Eigen::Vector3d, 4> CalibrationTarget::TagSquare(int tag_id) const {
  std::array<Eigen::Vector3d, 4> corners;
  for (int j = 0; j < 4; ++j) corners[j] = points[PointIndex(tag_id, j)];
  return corners;
}

double CalibrationTarget::TagBitSize() const {
  ORG_CHECK(type == TargetType::kAprilgrid) << "TagBitSize() of a checkerboard";
  return aprilgrid.tag_size / kAprilgridTagBits;
}

std::vector<TargetRect> CalibrationTarget::CornerSquares() const {
  ORG_CHECK(type == TargetType::kAprilgrid) << "CornerSquares() of a checkerboard";
  const double s = aprilgrid.tag_size;
  const double g = aprilgrid.tag_spacing * s;
  std::vector<TargetRect> squares;
  for (int j = 0; j <= aprilgrid.tag_rows; ++j) {
    for (int i = 0; i <= aprilgrid.tag_cols; ++i) {
      TargetRect r;
      r.max = Eigen::Vector2d(i * (s + g), j * (s + g));
      r.min = r.max - Eigen::Vector2d(g, g);
      squares.push_back(r);
    }
  }
  return squares;
}

int CalibrationTarget::NumSquaresX() const {
  ORG_CHECK(type == TargetType::kCheckerboard) << "NumSquaresX() of an aprilgrid";
  return checkerboard.target_rows + 1;
}

int CalibrationTarget::NumSquaresY() const {
  ORG_CHECK(type == TargetType::kCheckerboard) << "NumSquaresY() of an aprilgrid";
  return checkerboard.target_cols + 1;
}

TargetRect CalibrationTarget::Square(int i, int j) const {
  ORG_CHECK(i >= 0 && i < NumSquaresX() && j >= 0 && j < NumSquaresY()) << "square (" << i << ", " << j << ")";
  TargetRect r;
  r.min = Eigen::Vector2d((i - 1) * checkerboard.row_spacing, (j - 1) * checkerboard.col_spacing);
  r.max = Eigen::Vector2d(i * checkerboard.row_spacing, j * checkerboard.col_spacing);
  return r;
}

}  // namespace org
