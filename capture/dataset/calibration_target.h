#pragma once

// Calibration targets: Kalibr's `target.yaml` (formats.md s.5), read
// unchanged, and the target's geometry, numbered exactly as Kalibr's
// GridCalibrationTargetAprilgrid / GridCalibrationTargetCheckerboard number
// it, so that corner lists, target files and printed boards are exchangeable
// with Kalibr. The sim renders boards from this; calib detects them.
//
// TARGET FRAME (both kinds): metres, the board is the plane z = 0, z = x × y.
//
// ---------------------------------------------------------------- aprilgrid
//
//   target_type: aprilgrid, tagCols, tagRows, tagSize (m), tagSpacing (fraction)
//
// tagCols x tagRows tags of family tag36h11. Let S = tagSize (the edge of a
// tag's whole black square, data bits and black border) and g = tagSpacing·S
// (the white gap between neighbouring tags). Tag id t sits in tag column
// tc = t % tagCols and tag row tr = t / tagCols; its square is
//
//   x in [tc·(S+g), tc·(S+g) + S],  y in [tr·(S+g), tr·(S+g) + S].
//
// The origin is the outer corner of tag 0's square, x runs along tag
// columns (ids 0, 1, 2, ...), y along tag rows (id tagCols is above id 0).
//
// Points (Kalibr's `_points`): a grid of (2·tagRows) rows x (2·tagCols) cols
// of tag corners; point index i = r·(2·tagCols) + c at
//
//   x = (c/2)·(S+g) + (c%2)·S,   y = (r/2)·(S+g) + (r%2)·S,   z = 0.
//
// Tag t's four corners, in the order Kalibr's detector reports them (the
// apriltag corner order p[0..3], counter-clockwise seen with x right and y
// up), are the points
//
//   corner 0 = (x0, y0) = base,        corner 1 = (x1, y0) = base + 1,
//   corner 2 = (x1, y1) = base+cols+1, corner 3 = (x0, y1) = base + cols,
//   base = tr·2·cols + tc·2, cols = 2·tagCols.
//
// e.g. a 2x2 grid:          12--13  14--15
//                           | t2 |  | t3 |
//                            8---9  10--11
//                            4---5   6---7
//                    y ^    | t0 |  | t1 |
//                      |     0---1   2---3
//                      +--> x
//
// Drawing a tag (Kalibr's kalibr_create_target_pdf): the tag's S x S square
// is 10 x 10 "bits" of S/10: a black border 2 bits thick (Kalibr's
// blackTagBorder = 2, where the standard tag36h11 image has 1) around the
// 6 x 6 data bits of the tag36h11 code of id t, white where a code bit is 1.
// Seen with +x right and +y up (looking at the printed face, z towards the
// viewer), the data appear upright, as in the standard tag36h11 image of id
// t (its row 0 at the top, the code's most significant bit at the top left).
// So a detector built for the 1-bit border must look for the data in the
// central 6x6 of the 10x10 square. In addition a black square of side g
// touches each tag at each of its corners, diagonally (CornerSquares()), so
// that every tag corner is a checkerboard-like X for sub-pixel refinement;
// these squares fill the crossings of the white gaps. The black pattern spans
// Extent() = [-g, tagCols·(S+g)] x [-g, tagRows·(S+g)]; print or render a
// white margin of at least g around it.
//
// ---------------------------------------------------------------- checkerboard
//
//   target_type: checkerboard, targetCols, targetRows (inner corners),
//   rowSpacingMeters, colSpacingMeters
//
// Kalibr's checkerboard grid has targetRows rows and targetCols cols of inner
// corners; point index i = r·targetCols + c (OpenCV's findChessboardCorners
// order for cv::Size(targetCols, targetRows)) at
//
//   x = r · rowSpacingMeters,   y = c · colSpacingMeters,   z = 0
//
// (Kalibr's own convention: x grows with the ROW index). The board has
// (targetRows + 1) x (targetCols + 1) squares of rowSpacing x colSpacing;
// square (i, j), i = 0..targetRows along x, j = 0..targetCols along y, covers
// x in [(i-1)·rowSpacing, i·rowSpacing], y in [(j-1)·colSpacing, j·colSpacing]
// and is black when i + j is even (the square at the origin's lower-left,
// x < 0 and y < 0, is black, as in Kalibr's PDF). Extent() =
// [-rowSpacing, targetRows·rowSpacing] x [-colSpacing, targetCols·colSpacing].

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace org {

enum class TargetType { kAprilgrid, kCheckerboard };

// "aprilgrid" / "checkerboard" (Kalibr's target_type values).
std::string TargetTypeToString(TargetType type);

// Number of codes of tag36h11 (ids 0..586).
inline constexpr int kTag36h11NumCodes = 587;
// Bits across one Kalibr aprilgrid tag: 6 data + 2 x 2 black border.
inline constexpr int kAprilgridTagBits = 10;
// Black border of a Kalibr aprilgrid tag, in bits.
inline constexpr int kAprilgridBorderBits = 2;

struct AprilgridParams {
  int tag_cols = 6;          // tags along x (tagCols)
  int tag_rows = 6;          // tags along y (tagRows)
  double tag_size = 0.088;   // m, edge of a tag's black square (tagSize)
  double tag_spacing = 0.3;  // gap between tags as a fraction of tag_size (tagSpacing)
  // Empty when valid, else what is wrong (names the Kalibr key).
  std::string Validate() const;
};

struct CheckerboardParams {
  int target_cols = 6;            // inner corners per row, along y (targetCols)
  int target_rows = 7;            // inner corner rows, along x (targetRows)
  double row_spacing = 0.06;      // m, square edge along x (rowSpacingMeters)
  double col_spacing = 0.06;      // m, square edge along y (colSpacingMeters)
  std::string Validate() const;
};

// An axis-aligned rectangle in the target plane (m).
struct TargetRect {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

// (tag id, corner 0..3) of an aprilgrid point.
struct TagCorner {
  int tag_id = 0;
  int corner = 0;
};

struct CalibrationTarget {
  TargetType type = TargetType::kAprilgrid;
  AprilgridParams aprilgrid;        // when type == kAprilgrid
  CheckerboardParams checkerboard;  // when type == kCheckerboard

  // Kalibr's point grid: aprilgrid 2·tagRows x 2·tagCols, checkerboard
  // targetRows x targetCols; points[i] is Kalibr's point i (z = 0).
  int grid_rows = 0;
  int grid_cols = 0;
  std::vector<Eigen::Vector3d> points;

  // Builders; throw org::Error naming the bad parameter.
  static CalibrationTarget Aprilgrid(const AprilgridParams& params);
  static CalibrationTarget Checkerboard(const CheckerboardParams& params);

  // Reads a Kalibr target.yaml; FormatError naming file, line and key.
  static CalibrationTarget Read(const std::filesystem::path& path);
  static CalibrationTarget Parse(const std::string& text, const std::string& name);
  // Writes Kalibr's keys atomically.
  void Write(const std::filesystem::path& path) const;
  std::string ToYaml() const;

  int NumPoints() const { return static_cast<int>(points.size()); }
  // Point index of grid row r, column c (Kalibr's gridCoordinatesToPoint).
  int GridIndex(int row, int col) const { return row * grid_cols + col; }
  // The black pattern's bounding box (see the header comment).
  TargetRect Extent() const;
  // "aprilgrid 6x6 tags of 0.088 m, spacing 0.3" / "checkerboard 7x6 inner corners of 0.06 x 0.06 m".
  std::string Describe() const;

  // ---- aprilgrid only (ORG_CHECK on a checkerboard)
  int NumTags() const;
  // Kalibr point index of corner `corner` (0..3) of tag `tag_id`.
  int PointIndex(int tag_id, int corner) const;
  TagCorner TagCornerOfPoint(int point_index) const;
  // The tag's S x S square: corners 0..3 in Kalibr's detection order.
  std::array<Eigen::Vector3d, 4> TagSquare(int tag_id) const;
  // Edge of one bit: tag_size / 10.
  double TagBitSize() const;
  // The (tagCols+1)·(tagRows+1) black squares of side g at the gap crossings.
  std::vector<TargetRect> CornerSquares() const;

  // ---- checkerboard only
  int NumSquaresX() const;  // targetRows + 1
  int NumSquaresY() const;  // targetCols + 1
  TargetRect Square(int i, int j) const;
  bool SquareIsBlack(int i, int j) const { return (i + j) % 2 == 0; }
};

}  // namespace org
