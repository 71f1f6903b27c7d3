#include "detect/detector.h"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <map>
#include <optional>

#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "core/error.h"
#include "core/ground_homography.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/stopwatch.h"
#include "detect/floor_position.h"

namespace org::detect {
namespace {

using Clock = SteadyClock;

// Maps full-size pixels to working pixels: u' + 0.5 = f (u + 0.5).
Eigen::Matrix3d PixelScaling(double f) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(0, 0) = S(1, 1) = f;
  S(0, 2) = S(1, 2) = 0.5 * f - 0.5;
  return S;
}

// Working pixels per full-image pixel of an analysed frame.
double WorkFromFull(const FrameAnalysis& a) { return static_cast<double>(a.work_size.width) / a.full_size.width; }

// Boxes found after the pool (working pixels), described with the working
// scorer's objectness of each, not yet scored.
std::vector<ScoredBox> DescribeWithObjectness(const FrameAnalysis& a, const std::vector<cv::Rect2f>& boxes) {
  const std::vector<float> objectness = a.scorer->Score(boxes);
  std::vector<ScoredBox> described(boxes.size());
  tbb::parallel_for(size_t(0), boxes.size(),
                    [&](size_t i) { described[i] = a.describer->Describe(boxes[i], objectness[i]); });
  return described;
}

}  // namespace

std::string ScoringVariantToString(ScoringVariant v) {
  switch (v) {
    case ScoringVariant::kAR: return "AR";
    case ScoringVariant::kAGR: return "AGR";
    case ScoringVariant::kAGRNoHomographyError: return "AGR-no-homography-error";
    case ScoringVariant::kAGRNoDeviationAngle: return "AGR-no-deviation-angle";
    case ScoringVariant::kAGRPlusAR: return "AGR+AR";
  }
  return "?";
}

ScoringVariant ScoringVariantFromString(const std::string& name) {
  for (ScoringVariant v : {ScoringVariant::kAR, ScoringVariant::kAGR, ScoringVariant::kAGRNoHomographyError,
                           ScoringVariant::kAGRNoDeviationAngle, ScoringVariant::kAGRPlusAR}) {
    if (ScoringVariantToString(v) == name) return v;
  }
  throw UsageError("unknown scoring variant '" + name +
                   "' (expected AR, AGR, AGR-no-homography-error, AGR-no-deviation-angle or AGR+AR)");
}

std::string GeometryForestOf(ScoringVariant v) {
  switch (v) {
    case ScoringVariant::kAR: return kForestAR;
    case ScoringVariant::kAGRNoHomographyError: return kForestAGRNoHomographyError;
    case ScoringVariant::kAGRNoDeviationAngle: return kForestAGRNoDeviationAngle;
    default: return kForestAGR;
  }
}

ScoredBy RouteBox(const BoxGeometry& geometry, bool has_pair, ScoringVariant variant, double tau_gc) {
  if (variant == ScoringVariant::kAR || !has_pair || !geometry.valid()) return ScoredBy::kAR;
  if (variant == ScoringVariant::kAGRPlusAR && geometry.confidence < tau_gc) return ScoredBy::kAR;
  return ScoredBy::kAGR;
}

ProposalOptions DetectionProposalOptions() {
  ProposalOptions options;
  options.beta = 0.9f;
  options.tighten_to_border = true;
  return options;
}

bool DetectorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (working_width < 0) return fail("working_width must be >= 0 (0 = full size)");
  if (working_width > 0 && working_width < 32) return fail("working_width must be >= 32 px");
  if (tracking_width < 0) return fail("tracking_width must be >= 0 (0 = the working width)");
  if (tracking_width > 0 && tracking_width < 32) return fail("tracking_width must be >= 32 px");
  if (max_proposals < 0) return fail("max_proposals must be >= 0 (0 = all)");
  if (!(confidence_threshold >= 0)) return fail("confidence_threshold (tau_gc) must be >= 0");
  return edges.Check(why) && points.Check(why) && proposals.Check(why) && far_floor.Check(why) && pairing.Check(why) &&
         tracker.Check(why) && yaw_refinement.Check(why) && parallax.Check(why) && geometry_proposals.Check(why) &&
         map.Check(why) && instances.Check(why) && relocalisation.Check(why) && thin_boxes.Check(why);
}

DetectorOptions DetectorOptions::FromModel(const ObstacleModel& model) {
  DetectorOptions options;
  options.working_width = model.info.working_width;
  options.tracking_width = model.info.tracking_width;
  options.pairing.min_travel_m = model.info.min_travel_m;
  if (model.info.edge_method == "structured-forest") {
    options.edges.method = EdgeMethod::kStructuredForest;
    options.edges.model_path = model.info.edge_model;
  }
  options.proposals.kappa = model.info.proposal_kappa;
  options.proposals.refine_at_least_max_boxes = model.info.proposal_refine_at_least_max_boxes;
  options.proposals.refine_best_direction = model.info.proposal_refine_best_direction;
  options.proposals.mirror_splits = model.info.proposal_mirror_splits;
  options.proposals.large_boxes = model.info.proposal_large_boxes;
  options.proposals.large_min_side = model.info.proposal_large_min_side;
  options.tracker.start_at_floor_prediction = model.info.tracker_starts_at_floor_prediction;
  options.tracker.retry_from_x_fb_px = model.info.tracker_retry_from_x_fb_px;
  options.tracker.max_points = model.info.tracker_max_points;
  options.yaw_refinement.enabled = model.info.yaw_refinement;
  options.geometry_proposals.enabled = model.info.geometry_proposals;
  options.confidence_threshold = model.info.confidence_threshold;
  options.parallax.max_epipolar_residual = model.info.max_epipolar_residual;
  return options;
}

void DetectorOptions::RecordIn(ObstacleModelInfo* info) const {
  info->working_width = working_width;
  info->tracking_width = tracking_width;
  info->min_travel_m = pairing.min_travel_m;
  info->edge_method = EdgeMethodName(edges.method);
  info->edge_model = edges.method == EdgeMethod::kStructuredForest ? edges.model_path : std::string();
  info->proposal_kappa = proposals.kappa;
  info->proposal_refine_at_least_max_boxes = proposals.refine_at_least_max_boxes;
  info->proposal_refine_best_direction = proposals.refine_best_direction;
  info->proposal_mirror_splits = proposals.mirror_splits;
  info->proposal_large_boxes = proposals.large_boxes;
  info->proposal_large_min_side = proposals.large_min_side;
  info->tracker_starts_at_floor_prediction = tracker.start_at_floor_prediction;
  info->tracker_retry_from_x_fb_px = tracker.retry_from_x_fb_px;
  info->tracker_max_points = tracker.max_points;
  info->yaw_refinement = yaw_refinement.enabled;
  info->geometry_proposals = geometry_proposals.enabled;
  info->confidence_threshold = confidence_threshold;
  info->max_epipolar_residual = parallax.max_epipolar_residual;
}

Detector::Detector(DetectorOptions options, CalibrationBundle calibration, ObstacleModel model)
    : options_(std::move(options)), calibration_(std::move(calibration)), model_(std::move(model)) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("detector options: " + why);
  calibration_.Validate("detector calibration");
  const bool analysis_only = model_.ForestNames().empty();
  if (!analysis_only) {
    model_.Forest(kForestAR);
    if (options_.variant != ScoringVariant::kAR) model_.Forest(GeometryForestOf(options_.variant));
  }
  if (!analysis_only && model_.info.working_width != options_.working_width) {
    Log().warn("detector: working width {} differs from the model's {} (features are resolution dependent)",
               options_.working_width, model_.info.working_width);
  }
  if (!analysis_only && model_.info.tracking_width != options_.tracking_width) {
    Log().info("detector: tracking width {} differs from the model's {} (0 = the working width)",
               options_.tracking_width, model_.info.tracking_width);
  }
  if (!analysis_only && !calibration_.has_ground && model_.ReadsFeatures(kFirstGroundFeature, kLastGroundFeature)) {
    throw Error("detector: the model reads the floor-position or parallax-height features (floor_distance, ..., "
                "parallax_height; box_features.h) and the calibration has no ground plane (run `org calib ground`)");
  }
  edge_detector_ = CreateEdgeDetector(options_.edges);
}

cv::Size WorkingSize(cv::Size full_size, int working_width) {
  if (working_width <= 0 || working_width >= full_size.width) return full_size;
  const double f = static_cast<double>(working_width) / full_size.width;
  return cv::Size(static_cast<int>(std::lround(full_size.width * f)), static_cast<int>(std::lround(full_size.height * f)));
}

double Detector::WorkingScale(cv::Size full_size) const {
  if (options_.working_width <= 0 || options_.working_width >= full_size.width) return 1.0;
  return static_cast<double>(options_.working_width) / full_size.width;
}

cv::Size Detector::TrackingSize(cv::Size full_size) const {
  if (options_.tracking_width <= 0) return WorkingSize(full_size, options_.working_width);
  return WorkingSize(full_size, options_.tracking_width);
}

CameraModel Detector::WorkingCamera(cv::Size full_size) const {
  const double to_image = static_cast<double>(full_size.width) / calibration_.camera.width;
  return calibration_.camera.Scaled(to_image * WorkingScale(full_size));
}

FrameContext Detector::Prepare(const cv::Mat& bgr, const Rigid3& odom_from_base) const {
  ORG_CHECK(!bgr.empty() && bgr.type() == CV_8UC3) << "detector input must be 8-bit BGR";
  FrameContext context;
  context.full_size = bgr.size();
  context.odom_from_base = odom_from_base;
  const cv::Size work = WorkingSize(bgr.size(), options_.working_width);
  if (work != bgr.size()) {
    cv::resize(bgr, context.bgr, work, 0, 0, cv::INTER_AREA);
  } else {
    context.bgr = bgr;
  }
  cv::cvtColor(context.bgr, context.gray, cv::COLOR_BGR2GRAY);
  const cv::Size track = TrackingSize(bgr.size());
  if (track == work) {
    context.tracking = BuildTrackingImage(context.gray, options_.tracker);
  } else {
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    if (track != bgr.size()) cv::resize(gray, gray, track, 0, 0, cv::INTER_AREA);
    context.tracking = BuildTrackingImage(gray, options_.tracker);
  }
  if (options_.far_floor.enabled && calibration_.has_ground) {
    const cv::Range rows = FarFloorRows(WorkingCamera(bgr.size()), calibration_.ground, work, options_.far_floor);
    context.far_floor = CutFarFloorBand(bgr, work, rows, options_.far_floor);
  }
  return context;
}

// The appearance branch: EdgeBoxes' pool on the working edges, and the far
// floor's boxes (full-image pixels, with their working-pixel copies scored
// by the working edges). Writes a->scorer and the two stages' timings.
void Detector::AnalyzeAppearance(const FrameContext& current, const ProposalOptions& proposal_options,
                                 FrameAnalysis* a, std::vector<BoxProposal>* proposals,
                                 std::vector<FarFloorBox>* far_floor) const {
  auto t = Clock::now();
  a->scorer = std::make_shared<const EdgeBoxScorer>(a->edges, proposal_options);
  const EdgeBoxScorer& scorer = *a->scorer;
  *proposals = scorer.Propose();
  a->timings.proposals = MillisecondsSince(t);
  if (current.far_floor.empty()) return;
  t = Clock::now();
  const double f = WorkFromFull(*a);
  const FarFloorBand& band = current.far_floor;
  const EdgeMap band_edges = options_.far_floor.edges == FarFloorEdges::kGuided
                                 ? GuidedFarFloorEdges(band, a->edges, f)
                                 : edge_detector_->Detect(band.bgr);
  const double frame_area =
      (a->full_size.width / band.full_from_band_x) * (a->full_size.height / band.full_from_band_y);
  const ProposalOptions search = FarFloorSearchOptions(proposal_options, options_.far_floor, band.bgr.size(), frame_area);
  for (const cv::Rect2f& full : ProposeOnFarFloor(band, band_edges, search)) {
    const cv::Rect2f work(static_cast<float>(full.x * f), static_cast<float>(full.y * f),
                          static_cast<float>(full.width * f), static_cast<float>(full.height * f));
    far_floor->push_back({{work, scorer.Score(work)}, full});
  }
  a->timings.far_floor = MillisecondsSince(t);
}

// The geometry branch of a paired frame: the step's homographies (odometry
// or external), LK tracks of the edge points, the yaw refinement, parallax
// and the plane sweep. Writes a->homography, rotation_homography, gamma,
// yaw, parallax, below_floor_evidence and the stages' timings; reads the
// edge points only.
void Detector::AnalyzeGeometry(const FrameContext& current, const FrameContext& previous,
                               const Eigen::Matrix3d* external_homography, const CameraModel& camera,
                               FrameAnalysis* a) const {
  auto t = Clock::now();
  if (options_.homography_source == HomographySource::kExternal) {
    ORG_CHECK(external_homography != nullptr) << "HomographySource::kExternal needs a homography per pair";
    const Eigen::Matrix3d S = PixelScaling(WorkFromFull(*a));
    a->homography = S * *external_homography * S.inverse();
    a->rotation_homography = Eigen::Matrix3d::Identity();  // unknown: the parallax ratio reads the whole floor motion
  } else {
    const StepHomographies predicted = PredictStepHomographies(
        camera.K(), current.odom_from_base, previous.odom_from_base, calibration_.base_from_camera,
        calibration_.ground);
    a->homography = predicted.H;
    a->rotation_homography = predicted.H_inf;
  }
  a->gamma = TravelDirection(current.odom_from_base, previous.odom_from_base);
  const std::vector<size_t> keep = SubsampleIndices(a->edge_points.size(), options_.tracker.max_points);
  std::vector<cv::Point2f> points;
  points.reserve(keep.size());
  for (size_t i : keep) points.push_back(a->edge_points[i].pixel);
  // Edge points are in working pixels; tracking may run finer and gives them back in working pixels.
  std::vector<cv::Point2f> starts;
  if (options_.tracker.start_at_floor_prediction && calibration_.has_ground) {
    starts = FloorPredictions(points, camera, a->homography, calibration_.ground, a->work_size);
  }
  const std::vector<TrackedPoint> tracks = TrackPointsAtScale(current.tracking, previous.tracking, points,
                                                              a->work_size, options_.tracker,
                                                              starts.empty() ? nullptr : &starts);
  a->timings.tracking = MillisecondsSince(t);
  t = Clock::now();
  if (options_.homography_source == HomographySource::kOdometry && options_.yaw_refinement.enabled) {
    a->yaw = RefineStepYaw(tracks, camera, current.odom_from_base, previous.odom_from_base,
                           calibration_.base_from_camera, calibration_.ground, options_.yaw_refinement);
    if (a->yaw.applied) {
      const StepHomographies refined = PredictStepHomographies(
          camera.K(), current.odom_from_base, previous.odom_from_base, calibration_.base_from_camera,
          calibration_.ground, a->yaw.correction);
      a->homography = refined.H;
      a->rotation_homography = refined.H_inf;
    }
  }
  ParallaxOptions parallax_options = options_.parallax;
  if (options_.homography_source == HomographySource::kExternal) {
    parallax_options.max_epipolar_residual = 0;  // no rotation known: v is not the epipolar direction
  }
  a->parallax = ComputeParallax(tracks, camera, a->homography, a->gamma, a->rotation_homography, parallax_options);
  a->timings.parallax = MillisecondsSince(t);
  if (options_.map.plane_sweep.enabled && options_.homography_source == HomographySource::kOdometry &&
      calibration_.has_ground) {
    t = Clock::now();
    std::vector<PlaneHomography> planes;
    for (double h : options_.map.plane_sweep.heights) {
      GroundPlane plane = calibration_.ground;
      plane.distance -= h;  // n . X + d - h = 0: h above the floor
      planes.push_back({h, PredictStepHomographies(camera.K(), current.odom_from_base, previous.odom_from_base,
                                                   calibration_.base_from_camera, plane, a->yaw.correction)
                               .H});
    }
    a->below_floor_evidence = BelowFloorEvidence(current.gray, previous.gray, planes, camera, options_.map.plane_sweep);
    a->timings.plane_sweep = MillisecondsSince(t);
  }
}

FrameAnalysis Detector::Analyze(const FrameContext& current, const FrameContext* previous,
                                const Eigen::Matrix3d* external_homography,
                                const std::vector<cv::Rect>* extra_work_boxes) const {
  const auto start = Clock::now();
  FrameAnalysis a;
  a.full_size = current.full_size;
  a.work_size = current.bgr.size();
  a.bgr = current.bgr;
  const double f = WorkFromFull(a);
  const CameraModel camera = WorkingCamera(a.full_size);

  auto t = Clock::now();
  a.edges = edge_detector_->Detect(current.bgr);
  a.timings.edges = MillisecondsSince(t);
  t = Clock::now();
  a.edge_points = SelectEdgePoints(a.edges, options_.points);
  a.timings.edge_points = MillisecondsSince(t);
  // Greedy NMS keeps boxes in score order, so stopping it at max_proposals
  // gives the same boxes as keeping max_boxes and truncating (and is faster).
  ProposalOptions proposal_options = options_.proposals;
  if (options_.max_proposals > 0) {
    proposal_options.max_boxes = std::min(proposal_options.max_boxes, options_.max_proposals);
  }
  if (previous != nullptr) {
    ORG_CHECK(previous->bgr.size() == current.bgr.size()) << "paired frames differ in size";
  }
  a.has_pair = previous != nullptr;
  // The two branches touch disjoint members of `a` (see each), so they may
  // run at the same time (DetectorOptions::concurrent_branches).
  std::vector<BoxProposal> proposals;
  std::vector<FarFloorBox> far_floor;
  const auto appearance = [&] { AnalyzeAppearance(current, proposal_options, &a, &proposals, &far_floor); };
  if (previous == nullptr) {
    appearance();
  } else {
    const auto geometry = [&] { AnalyzeGeometry(current, *previous, external_homography, camera, &a); };
    if (options_.concurrent_branches) {
      tbb::parallel_invoke(appearance, geometry);
    } else {
      appearance();
      geometry();
    }
  }
  const EdgeBoxScorer& scorer = *a.scorer;
  if (a.has_pair && options_.geometry_proposals.enabled && calibration_.has_ground) {
    t = Clock::now();
    for (const cv::Rect2f& box : ProposeFromGeometry(a.parallax, camera, calibration_.ground, a.work_size,
                                                     options_.geometry_proposals, proposal_options)) {
      proposals.push_back({box, scorer.Score(box)});
    }
    a.timings.proposals += MillisecondsSince(t);
  }

  t = Clock::now();
  a.describer = std::make_shared<const BoxDescriber>(current.bgr, a.edges.strength, a.parallax, camera,
                                                     calibration_.has_ground ? &calibration_.ground : nullptr,
                                                     a.has_pair, f);
  const BoxDescriber& describer = *a.describer;
  // What to describe: each box with its extra index (-1: a proposal) and,
  // for the far floor's boxes, their finer sides in full-image pixels.
  struct ToDescribe {
    BoxProposal proposal;
    int extra_index = -1;
    std::optional<cv::Rect2f> full_box;
  };
  std::vector<ToDescribe> boxes;
  for (const BoxProposal& p : proposals) boxes.push_back({p, -1, std::nullopt});
  for (const auto& [p, full] : far_floor) boxes.push_back({p, -1, full});
  if (extra_work_boxes) {
    for (size_t k = 0; k < extra_work_boxes->size(); ++k) {
      BoxProposal extra{cv::Rect2f((*extra_work_boxes)[k]), 0.f};
      double best = 0;
      for (const BoxProposal& p : proposals) {
        const double iou = BoxIoU(extra.box, p.box);
        if (iou > best) {
          best = iou;
          extra.objectness = p.objectness;
        }
      }
      boxes.push_back({extra, static_cast<int>(k), std::nullopt});
    }
  }
  std::vector<ScoredBox> all(boxes.size());
  tbb::parallel_for(size_t(0), boxes.size(), [&](size_t i) {
    const ToDescribe& d = boxes[i];
    all[i] = describer.Describe(d.proposal.box, d.proposal.objectness);
    all[i].extra_index = d.extra_index;
    if (d.full_box && all[i].work_box.area() > 0) all[i].box = *d.full_box;
  });
  a.boxes.reserve(all.size());
  for (ScoredBox& b : all) {
    if (b.work_box.area() > 0 || b.extra_index >= 0) a.boxes.push_back(std::move(b));
  }
  a.timings.features = MillisecondsSince(t);
  a.timings.total = MillisecondsSince(start);
  return a;
}

FrameResult Detector::Score(const FrameAnalysis& analysis, ScoringVariant variant) const {
  const auto start = Clock::now();
  FrameResult r;
  r.has_pair = analysis.has_pair;
  r.yaw = analysis.yaw;
  r.timings = analysis.timings;
  const std::string geometry_forest = GeometryForestOf(variant);
  if (variant != ScoringVariant::kAR) model_.Forest(geometry_forest);  // throws naming what is missing

  auto t = Clock::now();
  r.boxes = analysis.boxes;
  const NamedForest& ar = model_.Forest(kForestAR);
  const NamedForest* agr = variant != ScoringVariant::kAR ? &model_.Forest(geometry_forest) : nullptr;
  auto score_boxes = [&](std::vector<ScoredBox>* boxes) {
    // Each forest scores its boxes in blocks, tree by tree (PredictBatch).
    std::vector<size_t> routed[2];  // indices of the boxes the AR, the AGR forest scores
    for (size_t i = 0; i < boxes->size(); ++i) {
      ScoredBox& b = (*boxes)[i];
      b.scored_by = RouteBox(b.geometry, analysis.has_pair, variant, options_.confidence_threshold);
      routed[b.scored_by == ScoredBy::kAGR ? 1 : 0].push_back(i);
    }
    for (int f = 0; f < 2; ++f) {
      const std::vector<size_t>& indices = routed[f];
      if (indices.empty()) continue;
      const NamedForest& forest = f == 1 ? *agr : ar;
      const size_t dims = forest.feature_indices.size();
      ORG_CHECK(dims <= static_cast<size_t>(kNumBoxFeatures))
          << "a forest reads " << dims << " features, more than the " << kNumBoxFeatures << " a box has";
      constexpr size_t kBlock = RegressionForest::kBatchBlock;
      tbb::parallel_for(size_t(0), (indices.size() + kBlock - 1) / kBlock, [&](size_t block) {
        const size_t begin = block * kBlock, count = std::min(kBlock, indices.size() - begin);
        float x[kBlock * kNumBoxFeatures] = {};
        float score[kBlock];
        for (size_t i = 0; i < count; ++i) {
          const ScoredBox& b = (*boxes)[indices[begin + i]];
          for (size_t k = 0; k < dims; ++k) x[i * dims + k] = b.features[forest.feature_indices[k]];
        }
        forest.forest.PredictBatch(x, dims, count, score);
        for (size_t i = 0; i < count; ++i) (*boxes)[indices[begin + i]].score = score[i];
      });
    }
    std::stable_sort(boxes->begin(), boxes->end(), [](const auto& x, const auto& y) { return x.score > y.score; });
  };
  score_boxes(&r.boxes);
  r.timings.scoring = MillisecondsSince(t);

  t = Clock::now();
  std::vector<ScoredBox> moves = Relocalise(analysis, r.boxes);
  score_boxes(&moves);
  r.timings.relocalisation = MillisecondsSince(t);
  t = Clock::now();
  std::vector<ScoredBox> thin = ThinBoxes(analysis, r.boxes, moves);
  score_boxes(&thin);
  r.timings.thin_boxes = MillisecondsSince(t);

  t = Clock::now();
  std::vector<MapBox> map_boxes;
  map_boxes.reserve(r.boxes.size());
  for (const ScoredBox& b : r.boxes) map_boxes.push_back({b.work_box, b.score});
  const std::vector<size_t> kept = SelectMapBoxes(map_boxes, options_.map);
  std::vector<MapBox> kept_boxes;
  for (size_t i : kept) {
    kept_boxes.push_back(map_boxes[i]);
    r.map_boxes.push_back(r.boxes[i]);
  }
  std::vector<cv::Mat> weights;
  if (options_.map.refinement.method != MapRefinement::kNone) {
    ORG_CHECK(!analysis.bgr.empty()) << "the map's colour refinement needs the analysis's working image";
    const BoxColourContrast contrast(analysis.bgr, options_.map.refinement);
    weights.resize(kept_boxes.size());
    const cv::Mat& evidence = analysis.below_floor_evidence;
    tbb::parallel_for(size_t(0), kept_boxes.size(), [&](size_t i) {
      weights[i] = contrast.Weights(kept_boxes[i].box);
      const cv::Rect box = kept_boxes[i].box & cv::Rect(0, 0, evidence.cols, evidence.rows);
      if (!evidence.empty() && weights[i].size() == box.size()) weights[i] = weights[i].mul(1.f - evidence(box));
    });
  }
  const cv::Mat work_map = ObstacleMap(kept_boxes, analysis.work_size, options_.map, weights.empty() ? nullptr : &weights);
  if (analysis.work_size != analysis.full_size) {
    cv::resize(work_map, r.probability, analysis.full_size, 0, 0, cv::INTER_LINEAR);
  } else {
    r.probability = work_map;
  }
  r.timings.map = MillisecondsSince(t);

  t = Clock::now();
  r.mask = ThresholdMap(r.probability, options_.instances.mask_threshold);
  r.instances = ExtractInstances(r.mask, r.probability, calibration_, options_.instances);
  r.timings.instances = MillisecondsSince(t);

  // The moves and the thin boxes (in decreasing score, a move before a thin
  // box of the same) join the boxes after the map was made of the pool's.
  const auto by_score = [](const ScoredBox& x, const ScoredBox& y) { return x.score > y.score; };
  std::vector<ScoredBox> after = std::move(moves);
  const auto thin_begin = after.insert(after.end(), std::make_move_iterator(thin.begin()),
                                       std::make_move_iterator(thin.end()));
  std::inplace_merge(after.begin(), thin_begin, after.end(), by_score);
  std::vector<ScoredBox> merged;
  merged.reserve(r.boxes.size() + after.size());
  std::merge(std::make_move_iterator(r.boxes.begin()), std::make_move_iterator(r.boxes.end()),
             std::make_move_iterator(after.begin()), std::make_move_iterator(after.end()), std::back_inserter(merged),
             by_score);
  r.boxes = std::move(merged);
  r.timings.total = analysis.timings.total + MillisecondsSince(start);
  return r;
}

std::vector<ScoredBox> Detector::Relocalise(const FrameAnalysis& analysis, const std::vector<ScoredBox>& scored) const {
  const RelocalisationOptions& reloc = options_.relocalisation;
  if ((reloc.count == 0 && reloc.trim_count == 0) || !analysis.scorer || !analysis.describer) return {};
  std::vector<size_t> parent;
  cv::Mat edge_integral;  // the edge trims' row and column sums
  if (reloc.trim_count > 0) cv::integral(analysis.edges.strength, edge_integral, CV_64F);
  const std::vector<cv::Rect> candidates =
      RelocalisationCandidates(scored, analysis.work_size, reloc, &parent, &edge_integral);
  std::vector<ScoredBox> moves =
      DescribeWithObjectness(analysis, std::vector<cv::Rect2f>(candidates.begin(), candidates.end()));
  for (ScoredBox& m : moves) m.relocalised = true;
  return moves;
}

std::vector<ScoredBox> Detector::ThinBoxes(const FrameAnalysis& analysis, const std::vector<ScoredBox>& scored,
                                           const std::vector<ScoredBox>& moves) const {
  if (options_.thin_boxes.count == 0 || !analysis.scorer || !analysis.describer) return {};
  std::vector<cv::Rect2f> listed;
  listed.reserve(scored.size() + moves.size());
  for (const ScoredBox& b : scored) listed.emplace_back(b.work_box);
  for (const ScoredBox& b : moves) listed.emplace_back(b.work_box);
  std::vector<cv::Rect2f> boxes;
  for (const BoxProposal& p : ProposeThinBoxes(*analysis.scorer, options_.proposals, options_.thin_boxes, listed)) {
    boxes.push_back(p.box);
  }
  // The search's objectness is its window's before tightening; the features
  // take the box's own, as the moves' do.
  return DescribeWithObjectness(analysis, boxes);
}

FrameResult Detector::Process(const FrameContext& current, const FrameContext* previous,
                              const Eigen::Matrix3d* external_homography) const {
  return Score(Analyze(current, previous, external_homography), options_.variant);
}

void Detector::DetectSequence(const Sequence& sequence,
                              const std::function<void(size_t, const FrameResult&)>& on_frame, bool quiet) const {
  std::vector<Rigid3> poses;
  for (const Frame& frame : sequence.frames()) poses.push_back(frame.odometry.odom_from_base);
  const auto pairs = PairSequence(poses, options_.pairing);
  std::map<size_t, FrameContext> contexts;  // recent frames, for pairing
  ProgressOptions progress_options;
  progress_options.quiet = quiet;
  Progress progress("detect " + sequence.id().ToString(), sequence.size(), progress_options);
  for (size_t t = 0; t < sequence.size(); ++t) {
    const auto prep_start = Clock::now();
    FrameContext current = Prepare(sequence.ReadImage(t), poses[t]);
    const double prepare_ms = MillisecondsSince(prep_start);
    const FrameContext* previous = pairs[t] ? &contexts.at(*pairs[t]) : nullptr;
    FrameResult result = Process(current, previous);
    result.timings.prepare = prepare_ms;
    result.timings.total += prepare_ms;
    on_frame(t, result);
    contexts.emplace(t, std::move(current));
    while (!contexts.empty() && contexts.begin()->first + options_.pairing.max_lookback_frames < t + 1) {
      contexts.erase(contexts.begin());
    }
    progress.Add(1);
  }
  progress.Finish();
}

}  // namespace org::detect
