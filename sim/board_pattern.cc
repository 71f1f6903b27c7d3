#include "sim/board_pattern.h"

#include <cmath>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include "core/error.h"

namespace org::sim {

BoardPattern::BoardPattern(const CalibrationTarget& target, double margin, int border_bits)
    : target_(target), border_bits_(border_bits) {
  ORG_CHECK(margin >= 0) << "board margin " << margin;
  ORG_CHECK(border_bits >= 1 && border_bits <= 3) << "border bits " << border_bits;
  const TargetRect extent = target.Extent();
  rect_.min = extent.min - Eigen::Vector2d::Constant(margin);
  rect_.max = extent.max + Eigen::Vector2d::Constant(margin);
  if (target.type == TargetType::kAprilgrid) {
    apriltag_family_t* family = tag36h11_create();
    ORG_CHECK(family->nbits == 36) << "tag36h11 with " << family->nbits << " bits";
    const int n = target.NumTags();
    ORG_CHECK(n <= static_cast<int>(family->ncodes)) << n << " tags but tag36h11 has " << family->ncodes;
    bits_.resize(n);
    for (int t = 0; t < n; ++t) {
      const uint64_t code = family->codes[t];
      for (uint32_t i = 0; i < family->nbits; ++i) {
        const int c = static_cast<int>(family->bit_x[i]) - 1, r = static_cast<int>(family->bit_y[i]) - 1;
        ORG_CHECK(c >= 0 && c < 6 && r >= 0 && r < 6) << "tag36h11 bit position " << c << "," << r;
        bits_[t][r][c] = (code >> (family->nbits - 1 - i)) & 1u;
      }
    }
    tag36h11_destroy(family);
  }
}

bool BoardPattern::AprilgridWhite(double x, double y) const {
  const AprilgridParams& p = target_.aprilgrid;
  const double s = p.tag_size, g = p.tag_spacing * p.tag_size, pitch = s + g;
  // Which tag column / row cell (square plus the gap after it)?
  const double fx = x / pitch, fy = y / pitch;
  const int tc = static_cast<int>(std::floor(fx)), tr = static_cast<int>(std::floor(fy));
  const double lx = x - tc * pitch, ly = y - tr * pitch;  // in [0, pitch)
  // Corner squares: in a gap crossing (lx >= S and ly >= S) of crossings
  // -1..tagCols-1 / -1..tagRows-1.
  const bool in_gap_x = lx >= s, in_gap_y = ly >= s;
  if (in_gap_x && in_gap_y) return !(tc >= -1 && tc < p.tag_cols && tr >= -1 && tr < p.tag_rows);
  if (in_gap_x || in_gap_y) return true;
  if (tc < 0 || tr < 0 || tc >= p.tag_cols || tr >= p.tag_rows) return true;
  const int n = 6 + 2 * border_bits_;
  const double bit = s / n;
  const int bx = std::min(n - 1, static_cast<int>(lx / bit));
  const int by_up = std::min(n - 1, static_cast<int>(ly / bit));
  const int row_from_top = n - 1 - by_up;
  const int c = bx - border_bits_, r = row_from_top - border_bits_;
  if (c < 0 || c >= 6 || r < 0 || r >= 6) return false;  // black border
  return bits_[tr * p.tag_cols + tc][r][c];
}

bool BoardPattern::CheckerboardWhite(double x, double y) const {
  const CheckerboardParams& p = target_.checkerboard;
  const int i = static_cast<int>(std::floor(x / p.row_spacing)) + 1;
  const int j = static_cast<int>(std::floor(y / p.col_spacing)) + 1;
  if (i < 0 || j < 0 || i > p.target_rows || j > p.target_cols) return true;
  return !target_.SquareIsBlack(i, j);
}

bool BoardPattern::IsWhite(double x, double y) const {
  return target_.type == TargetType::kAprilgrid ? AprilgridWhite(x, y) : CheckerboardWhite(x, y);
}

Color BoardPattern::At(const TexCoord& tc) const {
  const double x = tc.u + rect_.min.x(), y = tc.v + rect_.min.y();
  return IsWhite(x, y) ? Color(0.85f, 0.85f, 0.85f) : Color(0.03f, 0.03f, 0.03f);
}

int AddBoard(Scene* scene, std::shared_ptr<const BoardPattern> pattern, const Rigid3& world_from_target,
             double thickness) {
  const TargetRect& r = pattern->rect();
  scene->patterns.push_back(pattern);
  Material m;
  m.kind = TextureKind::kBoard;
  m.board = static_cast<int>(scene->patterns.size()) - 1;
  const int material = scene->AddMaterial(m);
  const Eigen::Vector3d centre(0.5 * (r.min.x() + r.max.x()), 0.5 * (r.min.y() + r.max.y()), -0.5 * thickness);
  const Rigid3 world_from_local = world_from_target * Rigid3(Eigen::Quaterniond::Identity(), centre);
  const Eigen::Vector3d half(0.5 * (r.max.x() - r.min.x()), 0.5 * (r.max.y() - r.min.y()), 0.5 * thickness);
  return scene->AddShape(MakeBox(world_from_local, half, material));
}

}  // namespace org::sim
