#include "detect/detector.h"

#include <algorithm>
#include <map>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/frame_pairing.h"
#include "detect/probability_map.h"
#include "sim/sim_sequence.h"

namespace org::detect {
namespace {

BoxGeometry Geometry(int tracked, float confidence) {
  BoxGeometry g;
  g.num_points = tracked;
  g.num_tracked = tracked;
  g.confidence = confidence;
  return g;
}

TEST(Detector, RoutesLowConfidenceAndPointlessBoxesToAR) {
  const double tau = 0.1;
  EXPECT_EQ(RouteBox(Geometry(5, 0.5f), true, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAGR);
  EXPECT_EQ(RouteBox(Geometry(5, 0.05f), true, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAR);
  EXPECT_EQ(RouteBox(Geometry(0, 0.0f), true, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAR);
  EXPECT_EQ(RouteBox(Geometry(5, 0.5f), false, ScoringVariant::kAGRPlusAR, tau), ScoredBy::kAR);
  // AGR alone ignores the confidence but still needs geometry; AR never uses it.
  EXPECT_EQ(RouteBox(Geometry(5, 0.05f), true, ScoringVariant::kAGR, tau), ScoredBy::kAGR);
  EXPECT_EQ(RouteBox(Geometry(0, 0.0f), true, ScoringVariant::kAGRNoDeviationAngle, tau), ScoredBy::kAR);
  EXPECT_EQ(RouteBox(Geometry(5, 0.5f), true, ScoringVariant::kAR, tau), ScoredBy::kAR);
}

TEST(Detector, VariantNames) {
  for (ScoringVariant v : {ScoringVariant::kAR, ScoringVariant::kAGR, ScoringVariant::kAGRNoHomographyError,
                           ScoringVariant::kAGRNoDeviationAngle, ScoringVariant::kAGRPlusAR}) {
    EXPECT_EQ(ScoringVariantFromString(ScoringVariantToString(v)), v);
  }
  EXPECT_THROW(ScoringVariantFromString("ARG"), UsageError);
  EXPECT_EQ(GeometryForestOf(ScoringVariant::kAGRPlusAR), kForestAGR);
  EXPECT_EQ(GeometryForestOf(ScoringVariant::kAGRNoHomographyError), kForestAGRNoHomographyError);
}

TEST(Detector, OptionsCheck) {
  DetectorOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.working_width = 10;
  EXPECT_FALSE(options.Check(&why));
  options = DetectorOptions();
  options.pairing.min_travel_m = 0;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("min_travel"), std::string::npos);
}

// Median homography error |a - H x| of the tracked points (working px).
double MedianTrackedError(const FrameAnalysis& analysis) {
  std::vector<float> errors;
  for (const PointParallax& p : analysis.parallax) {
    if (p.tracked) errors.push_back(p.error);
  }
  EXPECT_GT(errors.size(), 50u);
  if (errors.empty()) return 1e9;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}

TEST(Detector, TracksAtTheTrackingWidthAndReportsWorkingPixels) {
  sim::SimSequenceSpec spec;  // 320 x 180, 5 cm per frame
  spec.frames = 3;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  DetectorOptions options;
  options.working_width = 160;
  const Detector coarse(options, seq.calibration, ObstacleModel());
  options.tracking_width = 320;
  const Detector fine(options, seq.calibration, ObstacleModel());
  EXPECT_EQ(coarse.TrackingSize(cv::Size(320, 180)), cv::Size(160, 90));
  EXPECT_EQ(fine.TrackingSize(cv::Size(320, 180)), cv::Size(320, 180));

  const FrameContext s = fine.Prepare(seq.images[0], seq.odom_from_base[0]);
  const FrameContext t = fine.Prepare(seq.images[2], seq.odom_from_base[2]);
  EXPECT_EQ(t.bgr.size(), cv::Size(160, 90));
  EXPECT_EQ(t.tracking.size, cv::Size(320, 180));
  const FrameAnalysis a_fine = fine.Analyze(t, &s);
  const FrameAnalysis a_coarse =
      coarse.Analyze(coarse.Prepare(seq.images[2], seq.odom_from_base[2]),
                     &static_cast<const FrameContext&>(coarse.Prepare(seq.images[0], seq.odom_from_base[0])));
  ASSERT_EQ(a_fine.edge_points.size(), a_coarse.edge_points.size());  // same working-resolution stages
  ASSERT_EQ(a_fine.parallax.size(), a_coarse.parallax.size());
  for (size_t i = 0; i < a_fine.parallax.size(); ++i) EXPECT_EQ(a_fine.parallax[i].x, a_coarse.parallax[i].x);
  // Correspondences back in working pixels: the edge points (floor, walls,
  // the obstacle) are as far from H x as at the working width (1.5 px median
  // both; unscaled, a would lie at twice the coordinates, tens of px off).
  const double fine_error = MedianTrackedError(a_fine), coarse_error = MedianTrackedError(a_coarse);
  EXPECT_LT(fine_error, coarse_error + 0.5) << "coarse " << coarse_error;
}

// Three 320 x 180 frames, 6 cm apart, of a box 1 m ahead on a glossy floor.
sim::SimSequence BoxAhead(double reflection) {
  sim::SimSequenceSpec spec;
  spec.frames = 3;
  spec.step = 0.06;
  spec.obstacles = {sim::ObstacleType::kBox};
  spec.obstacle_distance = 1.0;
  spec.obstacle_lateral = 0.0;
  spec.reflection_strength = reflection;
  return sim::RenderSimSequence(spec);
}

// With geometry proposals on, a paired frame gets the boxes of the points
// standing above the floor on top of the edge boxes, one of them on the
// rendered obstacle (its label's bounding box), and unpaired frames none.
TEST(Detector, GeometryProposalsAddBoxesOnTheObstacle) {
  const sim::SimSequence seq = BoxAhead(0.6);
  DetectorOptions options;
  options.working_width = 320;
  options.far_floor.enabled = false;  // its boxes come after the proposals: the extra ones below are the geometry's
  const Detector plain(options, seq.calibration, ObstacleModel());
  options.geometry_proposals.enabled = true;
  const Detector with(options, seq.calibration, ObstacleModel());
  const FrameContext s = with.Prepare(seq.images[0], seq.odom_from_base[0]);
  const FrameContext t = with.Prepare(seq.images[2], seq.odom_from_base[2]);
  const FrameAnalysis a_plain = plain.Analyze(t, &s), a_with = with.Analyze(t, &s);
  ASSERT_GT(a_with.boxes.size(), a_plain.boxes.size());
  const cv::Rect2f obstacle(cv::boundingRect(seq.labels[2] >= 2));
  ASSERT_GT(obstacle.area(), 100.f);
  double best = 0;
  for (size_t i = a_plain.boxes.size(); i < a_with.boxes.size(); ++i) {
    best = std::max(best, BoxIoU(cv::Rect2f(a_with.boxes[i].work_box), obstacle));
  }
  EXPECT_GT(best, 0.5) << "obstacle " << obstacle;
  EXPECT_EQ(with.Analyze(t, nullptr).boxes.size(), plain.Analyze(t, nullptr).boxes.size());
}

// Far-floor proposals: on a 1280x720 frame, twice the working width, with a ground
// plane, the band's boxes come after the edge boxes, keep their finer sides
// in full-image pixels (off the working grid of 2 px), lie in the band's
// rows, and one fits the wallet 2.5 m ahead (IoU > 0.5); without a ground plane
// there are none, and at a working width of the input's the band is at the working scale.
TEST(Detector, FarFloorBoxesComeWithTheirFinerSides) {
  sim::SimSequenceSpec spec;
  spec.width = 1280;
  spec.height = 720;
  spec.frames = 1;
  spec.obstacles = {sim::ObstacleType::kWallet};
  spec.obstacle_distance = 2.5;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  DetectorOptions options;
  options.working_width = 640;
  options.far_floor.enabled = false;
  const Detector off(options, seq.calibration, ObstacleModel());
  options.far_floor.enabled = true;
  // The band's own edges (gradient, as the working ones here): the guided
  // edges follow the working edges, whose gradient flavour resolves a
  // wallet worse than the learned ones (far_floor_proposals_test.cc checks them).
  options.far_floor.edges = FarFloorEdges::kDetector;
  const Detector on(options, seq.calibration, ObstacleModel());
  const FrameContext context = on.Prepare(seq.images[0], seq.odom_from_base[0]);
  ASSERT_FALSE(context.far_floor.empty());
  EXPECT_EQ(context.far_floor.bgr.cols, 1120);  // 1.75 times the working width
  const FrameAnalysis a_off = off.Analyze(off.Prepare(seq.images[0], seq.odom_from_base[0]), nullptr);
  const FrameAnalysis a_on = on.Analyze(context, nullptr);
  ASSERT_GT(a_on.boxes.size(), a_off.boxes.size());
  EXPECT_GT(a_on.timings.far_floor, 0.0);
  const cv::Rect2f obstacle(cv::boundingRect(seq.labels[0] >= 2));
  ASSERT_GT(obstacle.area(), 50.f);
  double best_working = 0, best_far = 0;  // box IoU with the wallet's label
  int off_grid = 0;
  const cv::Rect& rows = context.far_floor.full_rows;
  for (size_t i = 0; i < a_on.boxes.size(); ++i) {
    const ScoredBox& b = a_on.boxes[i];
    const double iou = BoxIoU(b.box, obstacle);
    if (i < a_off.boxes.size()) {
      best_working = std::max(best_working, iou);
      continue;
    }
    best_far = std::max(best_far, iou);
    off_grid += std::fmod(b.box.x, 2.f) != 0.f || std::fmod(b.box.y, 2.f) != 0.f;
    EXPECT_GE(b.box.y, rows.y);
    EXPECT_LE(b.box.y + b.box.height, rows.y + rows.height);
    EXPECT_NEAR(b.work_box.x, b.box.x / 2, 1.0) << "the features see the box at the working scale";
  }
  EXPECT_GT(off_grid, 0);
  // The wallet and its reflection make one blob to gradient edges; a band
  // box still fits the wallet alone (box mapping checked: a wrong scale or
  // offset would leave it nowhere near).
  EXPECT_GT(best_far, 0.5) << "obstacle " << obstacle << ", best working box " << best_working;
  CalibrationBundle no_ground = seq.calibration;
  no_ground.has_ground = false;
  const Detector blind(options, no_ground, ObstacleModel());
  EXPECT_TRUE(blind.Prepare(seq.images[0], seq.odom_from_base[0]).far_floor.empty());
  options.working_width = 1280;
  const Detector full(options, seq.calibration, ObstacleModel());
  const FarFloorBand same = full.Prepare(seq.images[0], seq.odom_from_base[0]).far_floor;
  ASSERT_FALSE(same.empty()) << "no finer look at 1280, but the band is searched at the working scale";
  EXPECT_EQ(same.bgr.cols, 1280);
  EXPECT_DOUBLE_EQ(same.full_from_band_x, 1.0);
}

// The plane sweep's evidence is computed for paired frames when the map
// uses it (the default), and its reflection on the glossy floor reads as
// below it more than the obstacle does.
TEST(Detector, PlaneSweepEvidenceOnPairedFramesOnly) {
  const sim::SimSequence seq = BoxAhead(0.8);
  DetectorOptions options;
  options.working_width = 320;
  ASSERT_TRUE(options.map.plane_sweep.enabled);
  const Detector on(options, seq.calibration, ObstacleModel());
  const FrameContext s = on.Prepare(seq.images[0], seq.odom_from_base[0]);
  const FrameContext t = on.Prepare(seq.images[2], seq.odom_from_base[2]);
  const FrameAnalysis a = on.Analyze(t, &s);
  ASSERT_EQ(a.below_floor_evidence.size(), a.work_size);
  EXPECT_TRUE(on.Analyze(t, nullptr).below_floor_evidence.empty());
  const cv::Mat obstacle = seq.labels[2] >= 2;
  const cv::Rect box = cv::boundingRect(obstacle);
  ASSERT_GT(box.area(), 100);
  // The mirror image: the rows below the obstacle's box, as tall as it.
  const cv::Rect below(box.x, box.br().y + 2, box.width, std::min(box.height, a.work_size.height - box.br().y - 2));
  ASSERT_GT(below.height, 5);
  const double on_mirror = cv::mean(a.below_floor_evidence(below))[0];
  const double on_obstacle = cv::mean(a.below_floor_evidence, obstacle)[0];
  EXPECT_GT(on_mirror, 0.05);
  EXPECT_GT(on_mirror, 3 * on_obstacle) << "on the obstacle " << on_obstacle;
  options.map.plane_sweep.enabled = false;
  const Detector off(options, seq.calibration, ObstacleModel());
  EXPECT_TRUE(off.Analyze(t, &s).below_floor_evidence.empty());
}

TEST(Detector, TrackingWidthComesFromTheModelAndIsChecked) {
  ObstacleModel model;
  model.info.tracking_width = 1280;
  EXPECT_EQ(DetectorOptions::FromModel(model).tracking_width, 1280);
  EXPECT_EQ(DetectorOptions().tracking_width, 0);
  DetectorOptions options;
  options.tracking_width = 16;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("tracking_width"), std::string::npos);
}

// A model with AR only, reading `indices`, on a trivial forest.
ObstacleModel ModelReading(const std::vector<int>& indices) {
  NamedForest f;
  f.feature_indices = indices;
  RegressionData d;
  d.num_features = static_cast<int>(indices.size());
  std::vector<float> row(indices.size());
  for (int i = 0; i < 20; ++i) {
    std::fill(row.begin(), row.end(), 0.05f * i);
    d.Add(row.data(), 0.05f * i);
  }
  ForestOptions options;
  options.num_trees = 2;
  f.forest = RegressionForest::Train(d, options, &f.summary);
  ObstacleModel model;
  model.SetForest(kForestAR, std::move(f));
  return model;
}

// What the trainer records in a model, detection reads back: every
// setting FromModel takes, changed from its default, survives the round trip
// through the model file.
TEST(DetectorOptions, RecordInAndFromModelRoundTrip) {
  DetectorOptions o;
  o.working_width = 800;
  o.tracking_width = 1280;
  o.pairing.min_travel_m = 0.08;
  o.edges.method = EdgeMethod::kStructuredForest;
  o.edges.model_path = "edges.yml.gz";
  o.proposals.kappa = 1.5f;
  o.proposals.refine_at_least_max_boxes = true;
  o.proposals.refine_best_direction = true;
  o.proposals.mirror_splits = 123;
  o.proposals.large_boxes = 77;
  o.proposals.large_min_side = 0.3f;
  o.tracker.start_at_floor_prediction = false;
  o.tracker.retry_from_x_fb_px = 2.5f;
  o.tracker.max_points = 4500;
  o.yaw_refinement.enabled = true;  // files without it read false
  o.confidence_threshold = 0.03;
  o.parallax.max_epipolar_residual = 2.5f;
  ObstacleModel model = ModelReading({0, 1});
  o.RecordIn(&model.info);
  const DetectorOptions back = DetectorOptions::FromModel(ObstacleModel::Deserialize(model.Serialize(), "m"));
  EXPECT_EQ(back.working_width, 800);
  EXPECT_EQ(back.tracking_width, 1280);
  EXPECT_DOUBLE_EQ(back.pairing.min_travel_m, 0.08);
  EXPECT_EQ(back.edges.method, EdgeMethod::kStructuredForest);
  EXPECT_EQ(back.edges.model_path, "edges.yml.gz");
  EXPECT_FLOAT_EQ(back.proposals.kappa, 1.5f);
  EXPECT_TRUE(back.proposals.refine_at_least_max_boxes);
  EXPECT_TRUE(back.proposals.refine_best_direction);
  EXPECT_EQ(back.proposals.mirror_splits, 123);
  EXPECT_EQ(back.proposals.large_boxes, 77);
  EXPECT_FLOAT_EQ(back.proposals.large_min_side, 0.3f);
  EXPECT_FALSE(back.tracker.start_at_floor_prediction);
  EXPECT_FLOAT_EQ(back.tracker.retry_from_x_fb_px, 2.5f);
  EXPECT_EQ(back.tracker.max_points, 4500);
  EXPECT_TRUE(back.yaw_refinement.enabled);
  EXPECT_DOUBLE_EQ(back.confidence_threshold, 0.03);
  EXPECT_FLOAT_EQ(back.parallax.max_epipolar_residual, 2.5f);
  o.yaw_refinement.enabled = false;
  o.RecordIn(&model.info);
  EXPECT_FALSE(DetectorOptions::FromModel(ObstacleModel::Deserialize(model.Serialize(), "m")).yaw_refinement.enabled);
}


// Analyze runs its appearance branch (proposals, far-floor proposals) and
// its geometry branch (tracking, parallax, plane sweep) at the same time
// (DetectorOptions::concurrent_branches); the result is the one of running
// them one after the other, to the bit, geometry proposals and the scores'
// map included. An error in a branch reaches the caller.
TEST(Detector, ConcurrentBranchesGiveTheSequentialResult) {
  sim::SimSequenceSpec spec;
  spec.width = 1280;
  spec.height = 720;
  spec.frames = 3;
  spec.step = 0.06;
  spec.obstacles = {sim::ObstacleType::kBox, sim::ObstacleType::kWallet};
  spec.obstacle_distance = 1.5;
  spec.reflection_strength = 0.6;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  DetectorOptions options;
  options.working_width = 640;
  options.variant = ScoringVariant::kAR;
  options.geometry_proposals.enabled = true;
  ASSERT_TRUE(options.concurrent_branches);
  const ObstacleModel model = ModelReading({kFeatureCentreX, kFeatureCentreY});
  DetectorOptions sequential_options = options;
  sequential_options.concurrent_branches = false;
  const Detector concurrent(options, seq.calibration, model), sequential(sequential_options, seq.calibration, model);
  const FrameContext s = concurrent.Prepare(seq.images[0], seq.odom_from_base[0]);
  const FrameContext t = concurrent.Prepare(seq.images[2], seq.odom_from_base[2]);
  ASSERT_FALSE(t.far_floor.empty());
  const FrameAnalysis a = concurrent.Analyze(t, &s), b = sequential.Analyze(t, &s);
  ASSERT_TRUE(a.has_pair);
  EXPECT_GT(a.timings.tracking, 0.0);
  EXPECT_GT(a.timings.far_floor, 0.0);
  EXPECT_EQ(a.homography, b.homography);
  EXPECT_EQ(a.yaw.correction, b.yaw.correction);
  ASSERT_GT(a.parallax.size(), 100u);
  ASSERT_EQ(a.parallax.size(), b.parallax.size());
  for (size_t i = 0; i < a.parallax.size(); ++i) {
    EXPECT_EQ(a.parallax[i].x, b.parallax[i].x);
    EXPECT_EQ(a.parallax[i].ratio, b.parallax[i].ratio);
  }
  EXPECT_EQ(cv::norm(a.below_floor_evidence, b.below_floor_evidence, cv::NORM_INF), 0.0);
  ASSERT_GT(a.boxes.size(), 100u);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (size_t i = 0; i < a.boxes.size(); ++i) {
    EXPECT_EQ(a.boxes[i].box, b.boxes[i].box);
    EXPECT_EQ(a.boxes[i].objectness, b.boxes[i].objectness);
    for (int k = 0; k < kNumBoxFeatures; ++k) EXPECT_EQ(a.boxes[i].features[k], b.boxes[i].features[k]);
  }
  const FrameResult ra = concurrent.Score(a, ScoringVariant::kAR), rb = sequential.Score(b, ScoringVariant::kAR);
  ASSERT_EQ(ra.boxes.size(), rb.boxes.size());
  EXPECT_EQ(cv::norm(ra.probability, rb.probability, cv::NORM_INF), 0.0);
  // The geometry branch throws (an external homography source without one)
  // while the appearance branch runs.
  options.homography_source = HomographySource::kExternal;
  const Detector external(options, seq.calibration, model);
  EXPECT_THROW(external.Analyze(t, &s), Error);
}

// Relocalisation: the side and share moves and edge trims of the best boxes
// are scored like the pool's boxes (the describer gives a pool box its own
// features back, a move's objectness is the scorer's) and listed among the
// boxes, in decreasing score, but the map, mask and instances are the
// pool's alone.
TEST(Detector, RelocalisedBoxesAreScoredButNotPainted) {
  const sim::SimSequence seq = BoxAhead(0.6);
  DetectorOptions options;
  options.working_width = 320;
  options.variant = ScoringVariant::kAR;
  options.thin_boxes.count = 0;  // ThinBoxesAreScoredButNotPainted
  const ObstacleModel model = ModelReading({kFeatureCentreX, kFeatureCentreY});
  DetectorOptions off_options = options, trim_options = options;
  off_options.relocalisation.count = 0;
  off_options.relocalisation.trim_count = 0;
  trim_options.relocalisation.count = 0;  // the edge trims alone
  const Detector with(options, seq.calibration, model), off(off_options, seq.calibration, model),
      trims(trim_options, seq.calibration, model);
  const FrameContext s = with.Prepare(seq.images[0], seq.odom_from_base[0]);
  const FrameContext t = with.Prepare(seq.images[2], seq.odom_from_base[2]);
  const FrameAnalysis analysis = with.Analyze(t, &s);
  ASSERT_TRUE(analysis.describer && analysis.scorer);
  for (size_t i = 0; i < std::min<size_t>(analysis.boxes.size(), 20); ++i) {
    const ScoredBox& b = analysis.boxes[i];
    const ScoredBox again = analysis.describer->Describe(cv::Rect2f(b.work_box), b.objectness);
    EXPECT_EQ(again.work_box, b.work_box);
    EXPECT_EQ(again.box, b.box);
    for (int k = 0; k < kNumBoxFeatures; ++k) EXPECT_EQ(again.features[k], b.features[k]) << "feature " << k;
  }
  const FrameResult r = with.Score(analysis, ScoringVariant::kAR);
  const FrameResult r_off = off.Score(analysis, ScoringVariant::kAR);
  size_t moves = 0;
  std::vector<cv::Rect2f> move_boxes;
  for (size_t i = 0; i < r.boxes.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(r.boxes[i - 1].score, r.boxes[i].score);
    }
    if (!r.boxes[i].relocalised) continue;
    ++moves;
    move_boxes.push_back(cv::Rect2f(r.boxes[i].work_box));
  }
  // Eight side moves and three share moves of each of the 50 best boxes,
  // and the edge trims of the 200 best, less those in the pool or given
  // twice.
  const FrameResult r_trims = trims.Score(analysis, ScoringVariant::kAR);
  const size_t trim_moves = r_trims.boxes.size() - r_off.boxes.size();
  EXPECT_GT(trim_moves, 0u);
  EXPECT_LE(trim_moves, 200u);
  EXPECT_GT(moves, 11u * 40u);
  EXPECT_LE(moves, 11u * 50u + trim_moves);
  EXPECT_EQ(r.boxes.size(), r_off.boxes.size() + moves);
  const std::vector<float> objectness = analysis.scorer->Score(move_boxes);
  size_t j = 0;
  for (const ScoredBox& b : r.boxes) {
    if (b.relocalised) {
      EXPECT_FLOAT_EQ(b.objectness, objectness[j++]);
    }
  }
  for (const ScoredBox& b : r.map_boxes) EXPECT_FALSE(b.relocalised);
  ASSERT_EQ(r.map_boxes.size(), r_off.map_boxes.size());
  EXPECT_EQ(cv::norm(r.probability, r_off.probability, cv::NORM_INF), 0.0);
  EXPECT_EQ(r.instances.size(), r_off.instances.size());
  for (const ScoredBox& b : r_off.boxes) EXPECT_FALSE(b.relocalised);
  EXPECT_EQ(cv::norm(r_trims.probability, r_off.probability, cv::NORM_INF), 0.0);
}

// The thin boxes (thin_boxes.h) are scored and listed among the boxes, in
// decreasing score, each 6 to 12 times wider than tall and none a copy of a
// listed box, but the map, mask and instances are the pool's alone.
TEST(Detector, ThinBoxesAreScoredButNotPainted) {
  const sim::SimSequence seq = BoxAhead(0.6);
  DetectorOptions options;
  options.working_width = 320;
  options.variant = ScoringVariant::kAR;
  const ObstacleModel model = ModelReading({kFeatureCentreX, kFeatureCentreY});
  DetectorOptions off_options = options;
  off_options.thin_boxes.count = 0;
  const Detector with(options, seq.calibration, model), off(off_options, seq.calibration, model);
  const FrameContext s = with.Prepare(seq.images[0], seq.odom_from_base[0]);
  const FrameContext t = with.Prepare(seq.images[2], seq.odom_from_base[2]);
  const FrameAnalysis analysis = with.Analyze(t, &s);
  const FrameResult r = with.Score(analysis, ScoringVariant::kAR);
  const FrameResult r_off = off.Score(analysis, ScoringVariant::kAR);
  ASSERT_GT(r.boxes.size(), r_off.boxes.size());
  EXPECT_LE(r.boxes.size(), r_off.boxes.size() + static_cast<size_t>(options.thin_boxes.count));
  EXPECT_GT(r.timings.thin_boxes, 0.0);
  // The boxes of r_off, each once in r; the others are the thin ones.
  std::map<std::pair<int, int>, std::vector<cv::Rect>> by_corner;
  for (const ScoredBox& b : r_off.boxes) by_corner[{b.work_box.x, b.work_box.y}].push_back(b.work_box);
  size_t thin = 0;
  for (size_t i = 0; i < r.boxes.size(); ++i) {
    const ScoredBox& b = r.boxes[i];
    if (i > 0) {
      EXPECT_GE(r.boxes[i - 1].score, b.score);
    }
    auto& same = by_corner[{b.work_box.x, b.work_box.y}];
    const auto found = std::find(same.begin(), same.end(), b.work_box);
    if (found != same.end()) {
      same.erase(found);
      continue;
    }
    ++thin;
    EXPECT_FALSE(b.relocalised);
    EXPECT_GE(b.work_box.width, 6 * b.work_box.height - 1) << b.work_box;  // the box is tightened to whole pixels
    EXPECT_LE(b.work_box.width, 12 * b.work_box.height + 1) << b.work_box;
    double overlap = 0;
    for (const ScoredBox& o : r_off.boxes) overlap = std::max(overlap, BoxIoU(cv::Rect2f(b.work_box), cv::Rect2f(o.work_box)));
    EXPECT_LT(overlap, options.proposals.beta + 0.05) << b.work_box;  // whole pixels again
  }
  EXPECT_EQ(thin, r.boxes.size() - r_off.boxes.size());
  ASSERT_EQ(r.map_boxes.size(), r_off.map_boxes.size());
  EXPECT_EQ(cv::norm(r.probability, r_off.probability, cv::NORM_INF), 0.0);
  EXPECT_EQ(r.instances.size(), r_off.instances.size());
}

// Boxes get their floor position from the calibration's ground plane (lower
// in the image: nearer); a model that reads it refuses a calibration
// without one, a model of the paper's features does not.
TEST(Detector, FloorPositionComesFromTheGroundPlane) {
  sim::SimSequenceSpec spec;
  spec.frames = 1;
  const sim::SimSequence seq = sim::RenderSimSequence(spec);
  DetectorOptions options;
  options.variant = ScoringVariant::kAR;
  const Detector detector(options, seq.calibration, ObstacleModel());
  const FrameAnalysis a = detector.Analyze(detector.Prepare(seq.images[0], seq.odom_from_base[0]), nullptr);
  ASSERT_FALSE(a.boxes.empty());
  const ScoredBox* lowest = &a.boxes[0];
  const ScoredBox* highest = &a.boxes[0];
  for (const ScoredBox& b : a.boxes) {
    if (b.work_box.br().y > lowest->work_box.br().y) lowest = &b;
    if (b.work_box.br().y < highest->work_box.br().y) highest = &b;
  }
  ASSERT_LT(highest->work_box.br().y, lowest->work_box.br().y);
  EXPECT_GT(lowest->features[kFirstFloorPositionFeature], 0.f);
  EXPECT_LT(lowest->features[kFirstFloorPositionFeature], highest->features[kFirstFloorPositionFeature]);

  CalibrationBundle no_ground = seq.calibration;
  no_ground.has_ground = false;
  EXPECT_THROW(Detector(options, no_ground, ModelReading({0, 1, kFirstFloorPositionFeature})), Error);
  EXPECT_THROW(Detector(options, no_ground, ModelReading({0, 1, kFeatureParallaxHeight})), Error);  // needs c
  EXPECT_NO_THROW(Detector(options, no_ground, ModelReading({0, 1, kFeatureCentreY})));
}

TEST(FramePairing, MostRecentFrameFarEnough) {
  std::vector<Rigid3> poses;
  for (int i = 0; i < 20; ++i) poses.push_back(PlanarPose(0.01 * i, 0, 0));
  PairingOptions options;
  options.min_travel_m = 0.045;  // 5 steps of 0.01 m, clear of rounding
  EXPECT_FALSE(PairFrame(poses, 0, options));
  EXPECT_FALSE(PairFrame(poses, 4, options));
  EXPECT_EQ(PairFrame(poses, 5, options), 0u);
  EXPECT_EQ(PairFrame(poses, 12, options), 7u);
  options.max_lookback_frames = 3;
  EXPECT_FALSE(PairFrame(poses, 12, options));
  EXPECT_EQ(TravelDirection(poses[12], poses[7]), 1);
  EXPECT_EQ(TravelDirection(poses[7], poses[12]), -1);
  // Standing still: no partner.
  const std::vector<Rigid3> still(10, PlanarPose(1, 1, 0.3));
  for (const auto& p : PairSequence(still, PairingOptions())) EXPECT_FALSE(p);
}

}  // namespace
}  // namespace org::detect
