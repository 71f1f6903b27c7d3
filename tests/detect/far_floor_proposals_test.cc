#include "detect/far_floor_proposals.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/ground_plane.h"
#include "core/rigid3.h"
#include "detect/detector.h"
#include "detect/edge_map.h"

namespace org::detect {
namespace {

// A camera `height` above the floor pitched down by `pitch`, looking along
// the base's x axis (camera z = (cos p, 0, -sin p), x = -base y).
struct Rig {
  CameraModel camera;
  Rigid3 base_from_camera;
  Rig(cv::Size size, double height, double pitch, double focal) {
    camera.width = size.width;
    camera.height = size.height;
    camera.fx = camera.fy = focal;
    camera.cx = size.width / 2.0;
    camera.cy = size.height / 2.0;
    const Eigen::Vector3d z(std::cos(pitch), 0, -std::sin(pitch)), x(0, -1, 0);
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    base_from_camera = Rigid3(R, Eigen::Vector3d(0, 0, height));
  }
  GroundPlane Ground() const { return GroundPlaneFromExtrinsics(base_from_camera); }
  // The image row of the floor straight ahead at `distance` m (raised by `up`).
  double RowAhead(double distance, double up = 0) const {
    return camera.Project(base_from_camera.Inverse() * Eigen::Vector3d(distance, 0, up)).y();
  }
};

float IoU(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  return inter / (a.area() + b.area() - inter);
}

// The band spans the rows of the far floor raised by max_height down to the
// near floor: straight ahead is where a camera looking along the floor sees
// both extremes (the lowest near row and the highest far row).
TEST(FarFloorRows, SpanTheFloorBetweenTheDistancesWithTheObstaclesStandingThere) {
  const Rig rig(cv::Size(640, 360), 0.6, 20 * M_PI / 180, 460);
  FarFloorOptions options;
  options.near_distance = 1.5;
  options.far_distance = 4.0;
  options.max_height = 0.2;
  const cv::Range rows = FarFloorRows(rig.camera, rig.Ground(), cv::Size(640, 360), options);
  const double top = rig.RowAhead(4.0, 0.2), bottom = rig.RowAhead(1.5);
  ASSERT_GT(bottom, top + 40) << "the rig sees a band of floor";
  EXPECT_NEAR(rows.start, std::floor(top), 1);
  EXPECT_NEAR(rows.end, std::ceil(bottom) + 1, 1);
  // Farther and nearer distances widen it.
  options.near_distance = 1.2;
  options.far_distance = 6.0;
  const cv::Range wider = FarFloorRows(rig.camera, rig.Ground(), cv::Size(640, 360), options);
  EXPECT_LT(wider.start, rows.start);
  EXPECT_GT(wider.end, rows.end);
}

TEST(FarFloorRows, ClipToTheImageAndAreEmptyWithoutFloorInRange) {
  // Pitched down steeply: the far floor lies above the image's top.
  const Rig down(cv::Size(640, 360), 0.6, 30 * M_PI / 180, 460);
  ASSERT_LT(down.RowAhead(4.5, 0.25), 0);
  FarFloorOptions options;
  const cv::Range clipped = FarFloorRows(down.camera, down.Ground(), cv::Size(640, 360), options);
  EXPECT_EQ(clipped.start, 0);
  EXPECT_GT(clipped.end, 0);
  EXPECT_LE(clipped.end, 360);
  // Pitched up: the floor between 1.8 and 4.5 m lies below the image.
  const Rig up(cv::Size(640, 360), 0.6, -40 * M_PI / 180, 460);
  EXPECT_TRUE(FarFloorRows(up.camera, up.Ground(), cv::Size(640, 360), options).empty());
}

// Small dark boxes on a grainy floor, with sides off the working grid (the
// input is three times the working width).
struct SmallObjects {
  cv::Mat image;
  std::vector<cv::Rect> objects;
};
// The band at twice the working scale: a band pixel is 1.5 full px.
FarFloorOptions AtScaleTwo() {
  FarFloorOptions options;
  options.scale = 2;
  return options;
}

SmallObjects SmallObjectsOnAFloor() {
  SmallObjects s;
  s.image.create(1080, 1920, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(s.image, cv::RNG::NORMAL, cv::Scalar(150, 150, 150), cv::Scalar(4, 4, 4));
  s.objects = {{301, 520, 61, 22}, {802, 544, 47, 19}, {1405, 530, 89, 16}};
  for (const cv::Rect& r : s.objects) cv::rectangle(s.image, r, cv::Scalar(40, 50, 60), cv::FILLED);
  return s;
}

TEST(CutFarFloorBand, CutsTheRowsAtTheScaleWithContextAndMapsBack) {
  const SmallObjects s = SmallObjectsOnAFloor();
  FarFloorOptions options = AtScaleTwo();  // context 8 band px
  const FarFloorBand band = CutFarFloorBand(s.image, cv::Size(640, 360), cv::Range(160, 200), options);
  ASSERT_FALSE(band.empty());
  EXPECT_EQ(band.bgr.cols, 1280);
  // Working rows 160..200 are full rows 480..600, with 12 full rows (8 band px) of context.
  EXPECT_EQ(band.full_rows, cv::Rect(0, 468, 1920, 144));
  EXPECT_EQ(band.bgr.rows, 96);
  EXPECT_DOUBLE_EQ(band.full_from_band_x, 1.5);
  EXPECT_DOUBLE_EQ(band.full_from_band_y, 1.5);
  EXPECT_FALSE(band.top_is_border);
  EXPECT_FALSE(band.bottom_is_border);
  // Rows at the image's border are marked as such.
  const FarFloorBand low = CutFarFloorBand(s.image, cv::Size(640, 360), cv::Range(300, 360), options);
  EXPECT_TRUE(low.bottom_is_border);
  // An input of the working width has no finer look: its band is its own
  // rows (8 px of context), as they are.
  cv::Mat small;
  cv::resize(s.image, small, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
  const FarFloorBand same = CutFarFloorBand(small, cv::Size(640, 360), cv::Range(160, 200), options);
  ASSERT_FALSE(same.empty());
  EXPECT_EQ(same.full_rows, cv::Rect(0, 152, 640, 56));
  EXPECT_DOUBLE_EQ(same.full_from_band_x, 1.0);
  EXPECT_DOUBLE_EQ(same.full_from_band_y, 1.0);
  EXPECT_EQ(cv::norm(same.bgr, small(same.full_rows), cv::NORM_INF), 0.0);
  // No rows, no band.
  EXPECT_TRUE(CutFarFloorBand(s.image, cv::Size(640, 360), cv::Range(0, 0), options).empty());
  // A 1280-wide input at scale 3: capped at the input's width.
  cv::Mat mid;
  cv::resize(s.image, mid, cv::Size(1280, 720), 0, 0, cv::INTER_AREA);
  options.scale = 3;
  EXPECT_EQ(CutFarFloorBand(mid, cv::Size(640, 360), cv::Range(160, 200), options).bgr.cols, 1280);
}

TEST(FarFloorSearchOptions, ScaleTheAreasToTheFrameAndKeepTheBoxCount) {
  FarFloorOptions options;
  options.min_box_area_1080p = 200;
  options.max_box_area_1080p = 3000;
  options.max_boxes = 123;
  const cv::Size band(1280, 96);
  const double frame_area = 1280.0 * 720.0;
  const ProposalOptions o = FarFloorSearchOptions(ProposalOptions(), options, band, frame_area);
  // In the band's image, the areas are those of a 1280x720 frame: 200 and
  // 3000 px at 1920x1080 are (2/3)^2 of that.
  EXPECT_NEAR(MinBoxArea(o, band), 200 * 4.0 / 9.0, 1e-2);
  EXPECT_NEAR(MaxBoxArea(o, band), 3000 * 4.0 / 9.0, 1e-1);
  EXPECT_EQ(o.max_boxes, 123);
  EXPECT_EQ(o.mirror_splits, options.mirror_splits);
  EXPECT_EQ(o.large_boxes, 0);
  options.mirror_splits = 0;
  EXPECT_EQ(FarFloorSearchOptions(ProposalOptions(), options, band, frame_area).mirror_splits, 0);
}

TEST(FarFloorOptions, CheckNamesTheField) {
  FarFloorOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.mirror_splits = -1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("far_floor.mirror_splits"), std::string::npos) << why;
  options = FarFloorOptions();
  options.far_distance = options.near_distance;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("far_floor.far_distance"), std::string::npos) << why;
  options = FarFloorOptions();
  options.scale = 1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("far_floor.scale"), std::string::npos) << why;
}

// A far cable and its mirror image on a glossy floor are one blob with no
// edge between them: the band's boxes fit the blob, and only its upper
// half (the mirror splits) fits the cable.
TEST(ProposeOnFarFloor, UpperHalvesFitAnObstacleJoinedToItsReflection) {
  cv::Mat image(1080, 1920, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(image, cv::RNG::NORMAL, cv::Scalar(150, 150, 150), cv::Scalar(4, 4, 4));
  const cv::Rect cable(700, 530, 60, 12);  // aspect 5, within the search's 6
  cv::rectangle(image, cv::Rect(cable.x, cable.y, cable.width, 2 * cable.height), cv::Scalar(40, 50, 60), cv::FILLED);
  FarFloorOptions options = AtScaleTwo();
  const FarFloorBand band = CutFarFloorBand(image, cv::Size(640, 360), cv::Range(160, 200), options);
  const EdgeMap edges = CreateEdgeDetector({})->Detect(band.bgr);
  const double frame_area = 1280.0 * 720.0;
  const auto best_iou = [&](const FarFloorOptions& o) {
    float best = 0;
    for (const cv::Rect2f& b :
         ProposeOnFarFloor(band, edges, FarFloorSearchOptions(DetectionProposalOptions(), o, band.bgr.size(), frame_area))) {
      best = std::max(best, IoU(b, cv::Rect2f(cable)));
    }
    return best;
  };
  ASSERT_GT(options.mirror_splits, 0);
  EXPECT_GT(best_iou(options), 0.8f);
  options.mirror_splits = 0;
  EXPECT_LT(best_iou(options), 0.7f);
}

// The point of the stage: boxes of small objects with their sides to a
// band pixel (1.5 full px), where the working grid is 3 full px.
void ExpectFineBoxes(const SmallObjects& s, const FarFloorBand& band, const EdgeMap& edges) {
  FarFloorOptions options;
  const double frame_area = 1280.0 * 720.0;
  const std::vector<cv::Rect2f> boxes =
      ProposeOnFarFloor(band, edges, FarFloorSearchOptions(DetectionProposalOptions(), options, band.bgr.size(), frame_area));
  ASSERT_FALSE(boxes.empty());
  for (const cv::Rect& object : s.objects) {
    float best = 0;
    cv::Rect2f best_box;
    for (size_t i = 0; i < std::min<size_t>(boxes.size(), 100); ++i) {
      const float iou = IoU(boxes[i], cv::Rect2f(object));
      if (iou > best) best = iou, best_box = boxes[i];
    }
    EXPECT_GT(best, 0.85f) << "object " << object;
    EXPECT_NEAR(best_box.x, object.x, 2.f) << object;
    EXPECT_NEAR(best_box.x + best_box.width, object.x + object.width, 2.f) << object;
    EXPECT_NEAR(best_box.y, object.y, 2.f) << object;
    EXPECT_NEAR(best_box.y + best_box.height, object.y + object.height, 2.f) << object;
  }
  // Nothing touches the band's cut sides.
  for (const cv::Rect2f& b : boxes) {
    EXPECT_GT(b.y, band.full_rows.y + 0.5 * band.full_from_band_y) << b;
    EXPECT_LT(b.y + b.height, band.full_rows.y + band.full_rows.height - 0.5 * band.full_from_band_y) << b;
  }
}

TEST(ProposeOnFarFloor, FindsSmallObjectsToABandPixelWithTheBandsOwnEdges) {
  const SmallObjects s = SmallObjectsOnAFloor();
  const FarFloorBand band = CutFarFloorBand(s.image, cv::Size(640, 360), cv::Range(160, 200), AtScaleTwo());
  ExpectFineBoxes(s, band, CreateEdgeDetector({})->Detect(band.bgr));
}

TEST(ProposeOnFarFloor, FindsSmallObjectsToABandPixelWithGuidedEdges) {
  const SmallObjects s = SmallObjectsOnAFloor();
  cv::Mat work;
  cv::resize(s.image, work, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
  const EdgeMap work_edges = CreateEdgeDetector({})->Detect(work);
  const FarFloorBand band = CutFarFloorBand(s.image, cv::Size(640, 360), cv::Range(160, 200), AtScaleTwo());
  const EdgeMap guided = GuidedFarFloorEdges(band, work_edges, 1.0 / 3.0);
  ASSERT_EQ(guided.strength.size(), band.bgr.size());
  ExpectFineBoxes(s, band, guided);
}

// Guided edges keep the working edges' soft strengths at the band's
// gradient maxima, and nothing where the working edges have none.
TEST(GuidedFarFloorEdges, TakeTheWorkingStrengthsAtTheBandsGradientMaxima) {
  const SmallObjects s = SmallObjectsOnAFloor();
  cv::Mat work;
  cv::resize(s.image, work, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
  EdgeMap work_edges = CreateEdgeDetector({})->Detect(work);
  // Erase the working edges of the first object: its band edges go too.
  const cv::Rect first(s.objects[0].x / 3 - 3, s.objects[0].y / 3 - 3, s.objects[0].width / 3 + 6,
                       s.objects[0].height / 3 + 6);
  work_edges.strength(first).setTo(0);
  work_edges.soft(first).setTo(0);
  const FarFloorBand band = CutFarFloorBand(s.image, cv::Size(640, 360), cv::Range(160, 200), AtScaleTwo());
  const EdgeMap guided = GuidedFarFloorEdges(band, work_edges, 1.0 / 3.0);
  auto band_rect = [&](const cv::Rect& full, int margin) {
    return cv::Rect(cvRound(full.x / 1.5) - margin, cvRound((full.y - band.full_rows.y) / 1.5) - margin,
                    cvRound(full.width / 1.5) + 2 * margin, cvRound(full.height / 1.5) + 2 * margin);
  };
  double erased_max = 0, kept_max = 0;
  cv::minMaxLoc(guided.strength(band_rect(s.objects[0], 3)), nullptr, &erased_max);
  cv::minMaxLoc(guided.strength(band_rect(s.objects[1], 3)), nullptr, &kept_max);
  EXPECT_EQ(erased_max, 0.0);
  EXPECT_GT(kept_max, 0.5);
  // Thin: along a vertical side, one pixel per row.
  const cv::Rect& o = s.objects[2];
  const int row = cvRound((o.y + o.height / 2 - band.full_rows.y) / 1.5);
  const int left = cvRound(o.x / 1.5);
  int on = 0;
  for (int c = left - 4; c <= left + 4; ++c) on += guided.strength.at<float>(row, c) > 0;
  EXPECT_EQ(on, 1);
  // The floor away from the objects has no edges.
  EXPECT_EQ(cv::countNonZero(guided.strength(cv::Rect(1000, 20, 200, 50))), 0);
}

TEST(FarFloorOverrides, ApplyAndNameTheBadFlag) {
  FarFloorOptions options;
  FarFloorOverrides o;
  o.mode = "off";
  o.edges = "detector";
  o.scale = 1.5;
  o.max_boxes = 10;
  o.ApplyTo(&options);
  EXPECT_FALSE(options.enabled);
  EXPECT_EQ(options.edges, FarFloorEdges::kDetector);
  EXPECT_EQ(options.scale, 1.5);
  EXPECT_EQ(options.max_boxes, 10);
  FarFloorOverrides bad;
  bad.mode = "maybe";
  EXPECT_THROW(bad.ApplyTo(&options), UsageError);
  bad.mode.clear();
  bad.near_distance = 5;  // beyond far_distance
  try {
    bad.ApplyTo(&options);
    FAIL() << "near beyond far accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("far_floor.far_distance"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace org::detect
