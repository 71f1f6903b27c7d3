#include "capture/dataset/calibration_target.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/support/test_dir.h"

namespace org {
namespace {

using ::testing::HasSubstr;

using org::testing::ErrorOf;

TEST(Aprilgrid, PointsFollowKalibrNumbering) {
  // 2x2 tags of 0.1 m with spacing 0.3 (gap 0.03 m): Kalibr's example grid.
  const CalibrationTarget t = CalibrationTarget::Aprilgrid({2, 2, 0.1, 0.3});
  ASSERT_EQ(t.grid_rows, 4);
  ASSERT_EQ(t.grid_cols, 4);
  ASSERT_EQ(t.NumPoints(), 16);
  EXPECT_THAT(t.points[0], EigenNear(Eigen::Vector3d(0, 0, 0), 1e-15));
  EXPECT_THAT(t.points[1], EigenNear(Eigen::Vector3d(0.1, 0, 0), 1e-15));
  EXPECT_THAT(t.points[2], EigenNear(Eigen::Vector3d(0.13, 0, 0), 1e-15));
  EXPECT_THAT(t.points[3], EigenNear(Eigen::Vector3d(0.23, 0, 0), 1e-15));
  EXPECT_THAT(t.points[4], EigenNear(Eigen::Vector3d(0, 0.1, 0), 1e-15));
  EXPECT_THAT(t.points[8], EigenNear(Eigen::Vector3d(0, 0.13, 0), 1e-15));
  EXPECT_THAT(t.points[15], EigenNear(Eigen::Vector3d(0.23, 0.23, 0), 1e-15));
  // Tag corners in Kalibr's detection order (its computeObservation pIdx).
  EXPECT_EQ(t.PointIndex(0, 0), 0);
  EXPECT_EQ(t.PointIndex(0, 1), 1);
  EXPECT_EQ(t.PointIndex(0, 2), 5);
  EXPECT_EQ(t.PointIndex(0, 3), 4);
  EXPECT_EQ(t.PointIndex(1, 0), 2);
  EXPECT_EQ(t.PointIndex(2, 0), 8);
  EXPECT_EQ(t.PointIndex(3, 2), 15);
  const auto sq = t.TagSquare(3);
  EXPECT_THAT(sq[0], EigenNear(Eigen::Vector3d(0.13, 0.13, 0), 1e-15));
  EXPECT_THAT(sq[2], EigenNear(Eigen::Vector3d(0.23, 0.23, 0), 1e-15));
  EXPECT_DOUBLE_EQ(t.TagBitSize(), 0.01);
}

TEST(Aprilgrid, PointIndexAndTagCornerAreInverse) {
  const CalibrationTarget t = CalibrationTarget::Aprilgrid({6, 4, 0.088, 0.3});
  std::vector<int> seen(t.NumPoints(), 0);
  for (int id = 0; id < t.NumTags(); ++id) {
    for (int c = 0; c < 4; ++c) {
      const int i = t.PointIndex(id, c);
      ASSERT_GE(i, 0);
      ASSERT_LT(i, t.NumPoints());
      ++seen[i];
      const TagCorner tc = t.TagCornerOfPoint(i);
      EXPECT_EQ(tc.tag_id, id);
      EXPECT_EQ(tc.corner, c);
    }
    // Counter-clockwise with x right, y up: positive signed area.
    const auto q = t.TagSquare(id);
    double area = 0;
    for (int k = 0; k < 4; ++k) {
      area += q[k].x() * q[(k + 1) % 4].y() - q[(k + 1) % 4].x() * q[k].y();
    }
    EXPECT_NEAR(area / 2, 0.088 * 0.088, 1e-12);
  }
  for (int n : seen) EXPECT_EQ(n, 1);
}

TEST(Aprilgrid, CornerSquaresTouchTagCornersAndExtent) {
  const CalibrationTarget t = CalibrationTarget::Aprilgrid({3, 2, 0.1, 0.25});
  const auto squares = t.CornerSquares();
  ASSERT_EQ(squares.size(), 4u * 3u);
  const double g = 0.025;
  EXPECT_THAT(squares[0].min, EigenNear(Eigen::Vector2d(-g, -g), 1e-15));
  EXPECT_THAT(squares[0].max, EigenNear(Eigen::Vector2d(0, 0), 1e-15));
  // Every tag corner is the corner of exactly one corner square.
  for (const auto& p : t.points) {
    int touching = 0;
    for (const auto& s : squares) {
      for (double x : {s.min.x(), s.max.x()}) {
        for (double y : {s.min.y(), s.max.y()}) touching += std::abs(x - p.x()) < 1e-12 && std::abs(y - p.y()) < 1e-12;
      }
    }
    EXPECT_EQ(touching, 1);
  }
  const TargetRect e = t.Extent();
  EXPECT_THAT(e.min, EigenNear(Eigen::Vector2d(-g, -g), 1e-15));
  EXPECT_THAT(e.max, EigenNear(Eigen::Vector2d(3 * 0.125, 2 * 0.125), 1e-15));
}

TEST(Checkerboard, PointsFollowKalibrNumbering) {
  const CalibrationTarget t = CalibrationTarget::Checkerboard({4, 3, 0.05, 0.07});  // cols 4, rows 3
  ASSERT_EQ(t.grid_rows, 3);
  ASSERT_EQ(t.grid_cols, 4);
  ASSERT_EQ(t.NumPoints(), 12);
  // Kalibr: point r * cols + c at (r * rowSpacing, c * colSpacing, 0).
  EXPECT_THAT(t.points[1], EigenNear(Eigen::Vector3d(0, 0.07, 0), 1e-15));
  EXPECT_THAT(t.points[4], EigenNear(Eigen::Vector3d(0.05, 0, 0), 1e-15));
  EXPECT_THAT(t.points[11], EigenNear(Eigen::Vector3d(0.10, 0.21, 0), 1e-15));
  EXPECT_EQ(t.NumSquaresX(), 4);
  EXPECT_EQ(t.NumSquaresY(), 5);
  EXPECT_TRUE(t.SquareIsBlack(0, 0));
  EXPECT_FALSE(t.SquareIsBlack(1, 0));
  EXPECT_THAT(t.Square(0, 0).min, EigenNear(Eigen::Vector2d(-0.05, -0.07), 1e-15));
  EXPECT_THAT(t.Square(1, 1).min, EigenNear(Eigen::Vector2d(0, 0), 1e-15));
  EXPECT_THAT(t.Extent().max, EigenNear(Eigen::Vector2d(0.15, 0.28), 1e-15));
}

TEST(TargetYaml, RoundTripsBothKinds) {
  testing::TestDir dir;
  for (const CalibrationTarget& t :
       {CalibrationTarget::Aprilgrid({6, 5, 0.088, 0.3}), CalibrationTarget::Checkerboard({6, 7, 0.06, 0.055})}) {
    t.Write(dir / "target.yaml");
    const CalibrationTarget back = CalibrationTarget::Read(dir / "target.yaml");
    EXPECT_EQ(back.type, t.type);
    EXPECT_EQ(back.Describe(), t.Describe());
    ASSERT_EQ(back.points.size(), t.points.size());
    for (size_t i = 0; i < t.points.size(); ++i) EXPECT_EQ(back.points[i], t.points[i]);
  }
}

TEST(TargetYaml, ReadsKalibrFilesAsWritten) {
  const CalibrationTarget a = CalibrationTarget::Parse(
      "target_type: 'aprilgrid' #gridtype\ntagCols: 6               #number of apriltags\ntagRows: 6\n"
      "tagSize: 0.088           #size of apriltag, edge to edge [m]\ntagSpacing: 0.3\n",
      "april.yaml");
  EXPECT_EQ(a.NumTags(), 36);
  EXPECT_DOUBLE_EQ(a.aprilgrid.tag_size, 0.088);
  const CalibrationTarget c = CalibrationTarget::Parse(
      "target_type: 'checkerboard'\ntargetCols: 6\ntargetRows: 7\nrowSpacingMeters: 0.06\ncolSpacingMeters: 0.06\n",
      "checker.yaml");
  EXPECT_EQ(c.NumPoints(), 42);
}

TEST(TargetYaml, BadFilesNameTheKey) {
  auto parse = [](const std::string& text) { return ErrorOf([&] { CalibrationTarget::Parse(text, "t.yaml"); }); };
  EXPECT_THAT(parse("target_type: circlegrid\n"), HasSubstr("t.yaml:1: key 'target_type': expected 'aprilgrid' or"));
  EXPECT_THAT(parse("target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSize: 0.088\n"),
              HasSubstr("key 'tagSpacing': required key is missing"));
  EXPECT_THAT(parse("target_type: aprilgrid\ntagCols: 6\ntagRows: 0\ntagSize: 0.088\ntagSpacing: 0.3\n"),
              HasSubstr("t.yaml:3: key 'tagRows': expected an integer >= 1"));
  EXPECT_THAT(parse("target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSize: -1\ntagSpacing: 0.3\n"),
              HasSubstr("t.yaml:4: key 'tagSize': expected a positive number"));
  EXPECT_THAT(parse("target_type: aprilgrid\ntagCols: 30\ntagRows: 30\ntagSize: 0.01\ntagSpacing: 0.3\n"),
              HasSubstr("tag36h11 has only 587 ids"));
  EXPECT_THAT(parse("target_type: checkerboard\ntargetCols: 6\ntargetRows: 7\nrowSpacingMeters: abc\n"
                    "colSpacingMeters: 0.06\n"),
              HasSubstr("t.yaml:4: key 'rowSpacingMeters': expected a number, got 'abc'"));
}

TEST(TargetYaml, InvalidTargetIsNotWritten) {
  testing::TestDir dir;
  CalibrationTarget::Aprilgrid({6, 6, 0.088, 0.3}).Write(dir / "target.yaml");
  const std::string before = ReadTextFile(dir / "target.yaml");
  CalibrationTarget bad = CalibrationTarget::Checkerboard({6, 7, 0.06, 0.06});
  bad.checkerboard.row_spacing = 0;
  EXPECT_THROW(bad.Write(dir / "target.yaml"), Error);
  EXPECT_EQ(ReadTextFile(dir / "target.yaml"), before);
  EXPECT_THROW(CalibrationTarget::Aprilgrid({6, 6, 0.088, 0.0}), Error);
}

}  // namespace
}  // namespace org
