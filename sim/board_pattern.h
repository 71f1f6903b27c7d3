#pragma once

// Calibration boards as scene textures, drawn exactly as
// capture/dataset/calibration_target.h lays them out (Kalibr's geometry).
//
// AprilGrid: tag t's square [x0, x0 + S] x [y0, y0 + S] in the target frame
// is n = 6 + 2b bits across (b = border bits, Kalibr's 2); the border is
// black, data bit (column c, row r from the top, c, r in 0..5) is white
// when the tag36h11 code bit at family position (bit_x, bit_y) = (c + 1,
// r + 1) is 1 (libapriltag's tag36h11 codes and bit positions: position i
// holds code bit nbits - 1 - i). Rows count from the top, i.e. from y0 + S
// downwards, so the tag reads upright seen with x right and y up. The
// corner squares of side g fill the crossings of the gaps. Checkerboard:
// square (i, j) as in the target header. Everything else on the board
// (a white margin around Extent()) is white.
//
// The board is a thin box whose printed face is exactly the target's z = 0
// plane and whose body lies at z < 0 (behind the face); the face's texture
// coordinate (u, v) maps to target (x, y) = (u + rect.min.x, v + rect.min.y).

#include <array>
#include <memory>
#include <vector>

#include "capture/dataset/calibration_target.h"
#include "core/rigid3.h"
#include "sim/scene.h"

namespace org::sim {

class BoardPattern : public SurfacePattern {
 public:
  // `margin`: white border around the pattern (m); `border_bits`: black
  // border of aprilgrid tags in bits (2 = Kalibr, 1 = standard tag36h11).
  BoardPattern(const CalibrationTarget& target, double margin, int border_bits = kAprilgridBorderBits);

  // 1 = white, 0 = black at target-frame (x, y).
  bool IsWhite(double x, double y) const;
  Color At(const TexCoord& tc) const override;
  // The board's printed rectangle (pattern extent plus margin), target frame.
  const TargetRect& rect() const { return rect_; }
  const CalibrationTarget& target() const { return target_; }

 private:
  bool AprilgridWhite(double x, double y) const;
  bool CheckerboardWhite(double x, double y) const;

  CalibrationTarget target_;
  int border_bits_;
  TargetRect rect_;
  // Per tag: 6x6 data bits, [row from top][column], true = white.
  std::vector<std::array<std::array<bool, 6>, 6>> bits_;
};

// Adds the board to the scene at world_from_target (pattern index, a
// kBoard material and the box shape); returns the shape index.
int AddBoard(Scene* scene, std::shared_ptr<const BoardPattern> pattern, const Rigid3& world_from_target,
             double thickness = 0.005);

}  // namespace org::sim
