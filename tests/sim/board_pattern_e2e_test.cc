// Boards are drawn as calibration_target.h lays them out: tag ids decode
// with libapriltag, corners and board points land where the target says.

#include "sim/board_pattern.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sim/renderer.h"
#include "sim/rig.h"

namespace org::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

CalibrationTarget SmallGrid() {
  AprilgridParams p;
  p.tag_cols = 3;
  p.tag_rows = 2;
  p.tag_size = 0.08;
  p.tag_spacing = 0.3;
  return CalibrationTarget::Aprilgrid(p);
}

// A camera 0.5 m in front of the board's centre looking at it, image
// x along target x and image y along target -y.
Rigid3 FrontalView(const CalibrationTarget& target, double dist) {
  const TargetRect e = target.Extent();
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(1, 0, 0);
  r.col(1) = Eigen::Vector3d(0, -1, 0);
  r.col(2) = Eigen::Vector3d(0, 0, -1);
  return Rigid3(r, Eigen::Vector3d(0.5 * (e.min.x() + e.max.x()), 0.5 * (e.min.y() + e.max.y()), dist));
}

Scene BoardScene(std::shared_ptr<const BoardPattern> pattern, int* board_shape) {
  Scene scene;
  scene.has_floor = false;
  *board_shape = AddBoard(&scene, pattern, Rigid3());
  scene.ambient = Color(1.0f, 1.0f, 1.0f);
  scene.background = Color(0.5f, 0.5f, 0.5f);
  scene.Build();
  return scene;
}

TEST(BoardPattern, StandardBorderTagsDecodeWithTheirIdsAndCorners) {
  // With a 1-bit border the tags are standard tag36h11 images, which
  // libapriltag decodes: this checks bit positions, bit order and orientation.
  const CalibrationTarget target = SmallGrid();
  auto pattern = std::make_shared<BoardPattern>(target, 0.03, 1);
  int shape = 0;
  const Scene scene = BoardScene(pattern, &shape);
  SimRng rng(1);
  const CameraModel camera = MakeCamera(640, 480, 60 * kPi / 180, "none", rng);
  RenderOptions options;
  options.samples_per_axis = 3;
  options.noise_sigma = 0;
  const Rigid3 target_from_camera = FrontalView(target, 0.5);
  const RenderedView view = RenderView(scene, camera, target_from_camera, options);
  cv::Mat gray;
  cv::cvtColor(view.bgr, gray, cv::COLOR_BGR2GRAY);
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family);
  detector->quad_decimate = 1.0;
  image_u8_t im{gray.cols, gray.rows, static_cast<int32_t>(gray.step), gray.data};
  zarray_t* detections = apriltag_detector_detect(detector, &im);
  std::set<int> ids;
  const Rigid3 camera_from_target = target_from_camera.Inverse();
  for (int i = 0; i < zarray_size(detections); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(detections, i, &det);
    ids.insert(det->id);
    ASSERT_LT(det->id, target.NumTags());
    const auto square = target.TagSquare(det->id);
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d expected = camera.Project(camera_from_target * square[c]);
      // apriltag's corners are those of the black square; order as the header says.
      EXPECT_LT((Eigen::Vector2d(det->p[c][0], det->p[c][1]) - expected).norm(), 1.0)
          << "tag " << det->id << " corner " << c;
    }
  }
  apriltag_detections_destroy(detections);
  apriltag_detector_destroy(detector);
  tag36h11_destroy(family);
  EXPECT_EQ(ids.size(), static_cast<size_t>(target.NumTags()));
}

TEST(BoardPattern, KalibrLayoutHasTwoBitBordersAndCornerSquares) {
  const CalibrationTarget target = SmallGrid();
  const BoardPattern pattern(target, 0.03);
  const double s = 0.08, bit = s / 10, g = 0.3 * s;
  // Border 2 bits thick: black at 1.5 bits in, every tag.
  for (int t = 0; t < target.NumTags(); ++t) {
    const auto sq = target.TagSquare(t);
    EXPECT_FALSE(pattern.IsWhite(sq[0].x() + 1.5 * bit, sq[0].y() + 5 * bit));
    EXPECT_FALSE(pattern.IsWhite(sq[0].x() + 5 * bit, sq[0].y() + 1.5 * bit));
  }
  // Gap between tags white; gap crossings black; outside the extent white.
  EXPECT_TRUE(pattern.IsWhite(s + 0.5 * g, 0.5 * s));
  EXPECT_FALSE(pattern.IsWhite(s + 0.5 * g, s + 0.5 * g));
  EXPECT_FALSE(pattern.IsWhite(-0.5 * g, -0.5 * g));
  EXPECT_TRUE(pattern.IsWhite(-1.5 * g, -0.5 * g));
}

TEST(BoardPattern, MarkerOnTheBoardProjectsWhereRendered) {
  CheckerboardParams p;
  p.target_cols = 5;
  p.target_rows = 4;
  p.row_spacing = p.col_spacing = 0.04;
  const CalibrationTarget target = CalibrationTarget::Checkerboard(p);
  auto pattern = std::make_shared<BoardPattern>(target, 0.02);
  int shape = 0;
  Scene scene = BoardScene(pattern, &shape);
  // A disc at target point (0.05, 0.07, 0) in the board box's local frame.
  const Eigen::Vector3d point(0.05, 0.07, 0.0);
  const TargetRect& r = pattern->rect();
  const Eigen::Vector3d local = point - Eigen::Vector3d(0.5 * (r.min.x() + r.max.x()), 0.5 * (r.min.y() + r.max.y()), -0.0025);
  scene.decals.push_back(Decal{shape, local, 0.004, Color(1.0f, 0.0f, 1.0f)});
  SimRng rng(2);
  const CameraModel camera = MakeCamera(320, 240, 60 * kPi / 180, "equidistant", rng);
  RenderOptions options;
  options.noise_sigma = 0;
  for (double tilt : {0.0, 0.3, -0.4}) {
    Rigid3 view = FrontalView(target, 0.35);
    view = view * Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
    const RenderedView img = RenderView(scene, camera, view, options);
    double sx = 0, sy = 0, n = 0;
    for (int y = 0; y < img.bgr.rows; ++y)
      for (int x = 0; x < img.bgr.cols; ++x) {
        const cv::Vec3b c = img.bgr.at<cv::Vec3b>(y, x);
        if (c[0] == 255 && c[1] == 0 && c[2] == 255) sx += x, sy += y, n += 1;
      }
    ASSERT_GT(n, 5) << "tilt " << tilt;
    const Eigen::Vector2d expected = camera.Project(view.Inverse() * point);
    EXPECT_LT((Eigen::Vector2d(sx / n, sy / n) - expected).norm(), 0.5) << "tilt " << tilt;
  }
}

}  // namespace
}  // namespace org::sim
