#include "eval/eval_runner.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <sstream>

#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/ground_homography.h"
#include "core/quantile.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/stopwatch.h"
#include "detect/detector.h"
#include "detect/obstacle_model.h"
#include "eval/deviation_separability.h"
#include "eval/instance_breakdown.h"
#include "eval/obstacle_types.h"

namespace org::eval {

// The detector's types this file works with.
using detect::Detector;
using detect::DetectorOptions;
using detect::FrameAnalysis;
using detect::FrameContext;
using detect::FrameResult;
using detect::GeometryForestOf;
using detect::HomographySource;
using detect::ObstacleModel;
using detect::PairSequence;
using detect::PairingOptions;
using detect::PointParallax;
using detect::ScoredBox;
using detect::ScoredBy;
using detect::ScoringVariant;
using detect::ScoringVariantFromString;
using detect::ScoringVariantToString;

namespace {

using Clock = SteadyClock;

// Stable key of a frame for the perturbations (independent of run order).
uint64_t FrameKey(const std::string& name) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  return h;
}

struct VariantSpec {
  std::string name;
  ScoringVariant variant = ScoringVariant::kAGRPlusAR;
  bool feature_homography = false;
  std::string description;
};

std::vector<VariantSpec> SelectVariants(const EvalOptions& options, const ObstacleModel& model) {
  if (!options.variants) {
    const ScoringVariant v = ScoringVariantFromString(options.variant);
    return {{ScoringVariantToString(v), v, false, "odometry homography"}};
  }
  std::vector<VariantSpec> all = {
      {"AR", ScoringVariant::kAR, false, "appearance forest for every box"},
      {"AGR w/o homography error", ScoringVariant::kAGRNoHomographyError, false,
       "geometry forest trained without the homography error feature"},
      {"AGR w/o deviation angle", ScoringVariant::kAGRNoDeviationAngle, false,
       "geometry forest trained without the deviation angle feature"},
      {"AGR", ScoringVariant::kAGR, false, "geometry forest wherever a box has geometry"},
      {"AGR+AR", ScoringVariant::kAGRPlusAR, false, "the paper's AGFM, odometry homography"},
      {"AGR+AR (feature H)", ScoringVariant::kAGRPlusAR, true,
       "AGFM with H from feature matches + RANSAC instead of odometry"},
  };
  std::vector<VariantSpec> kept;
  for (const VariantSpec& spec : all) {
    const std::string forest = GeometryForestOf(spec.variant);
    if (spec.variant != ScoringVariant::kAR && !model.Has(forest)) {
      Log().warn("eval: model has no forest '{}': variant '{}' left out", forest, spec.name);
      continue;
    }
    kept.push_back(spec);
  }
  return kept;
}

struct Job {
  size_t sequence = 0;  // index into the opened sequences
  size_t frame = 0;     // frame index in the sequence
};

struct OpenedSequence {
  size_t root = 0;
  Sequence sequence;
  std::optional<LabelTypes> label_types;  // from ROOT/sim_<split>.json, if the root has one
};

// The variant the extra tables are for: the single one, or AGR+AR (odometry H) of the table.
size_t MainVariant(const std::vector<VariantSpec>& specs, const EvalOptions& options) {
  const std::string wanted = options.variants ? std::string("AGR+AR") : specs.front().name;
  for (size_t v = 0; v < specs.size(); ++v) {
    if (specs[v].name == wanted && !specs[v].feature_homography) return v;
  }
  return 0;
}

// The selected jobs: all, or `max_frames` evenly spread over them.
std::vector<Job> Subsample(const std::vector<Job>& jobs, size_t max_frames) {
  if (max_frames == 0 || jobs.size() <= max_frames) return jobs;
  std::vector<Job> out;
  for (size_t i = 0; i < max_frames; ++i) out.push_back(jobs[i * jobs.size() / max_frames]);
  return out;
}

// 0.2 -> "0.2" (no trailing zeros).
std::string FormatMetres(double m) {
  std::ostringstream out;
  out << m;
  return out.str();
}

// Confidence material of one analysed (odometry) frame with a partner.
struct ConfidenceSamples {
  std::vector<float> fb, confidence, yaw_correction;
  double lost_share_sum = 0;
  size_t yaw_pairs = 0;
  ConfidenceStats stats;
  void Add(const FrameAnalysis& a, double tau_gc) {
    if (!a.has_pair) return;
    ++yaw_pairs;
    if (a.yaw.applied) yaw_correction.push_back(static_cast<float>(std::abs(a.yaw.correction)));
    for (const PointParallax& p : a.parallax) {
      ++stats.points;
      if (p.tracked) {
        ++stats.tracked;
        fb.push_back(p.fb_error);
      }
    }
    for (const ScoredBox& b : a.boxes) {
      if (!b.geometry.valid()) continue;
      ++stats.boxes_with_geometry;
      stats.boxes_below_tau += b.geometry.confidence < tau_gc;
      confidence.push_back(b.geometry.confidence);
      lost_share_sum += 1.0 - static_cast<double>(b.geometry.num_tracked) / b.geometry.num_points;
    }
  }
  ConfidenceStats Finish(double tau_gc) {
    stats.tau_gc = tau_gc;
    stats.fb_median_px = Quantile(fb, 0.5);
    stats.fb_p90_px = Quantile(fb, 0.9);
    stats.fb_p99_px = Quantile(fb, 0.99);
    stats.confidence_p01 = Quantile(confidence, 0.01);
    stats.confidence_p10 = Quantile(confidence, 0.1);
    stats.confidence_median = Quantile(confidence, 0.5);
    stats.lost_share_mean = stats.boxes_with_geometry > 0 ? lost_share_sum / stats.boxes_with_geometry : 0;
    return stats;
  }
  YawRefinementStats FinishYaw(bool enabled) {
    YawRefinementStats y;
    y.enabled = enabled;
    y.pairs = yaw_pairs;
    y.applied = yaw_correction.size();
    y.abs_median_rad = Quantile(yaw_correction, 0.5);
    y.abs_p90_rad = Quantile(yaw_correction, 0.9);
    y.abs_max_rad = yaw_correction.empty() ? 0 : *std::max_element(yaw_correction.begin(), yaw_correction.end());
    return y;
  }
};

// Counts which forest scored each box of a result.
void CountRouting(const FrameResult& result, ScoringVariant variant, double tau_gc, RoutingStats* routing) {
  for (const ScoredBox& b : result.boxes) {
    ++routing->boxes;
    if (b.scored_by == ScoredBy::kAGR) {
      ++routing->by_agr;
    } else if (variant != ScoringVariant::kAR) {
      if (!result.has_pair || !b.geometry.valid()) ++routing->ar_no_geometry;
      else if (b.geometry.confidence < tau_gc) ++routing->ar_low_confidence;
    }
  }
}

nlohmann::json PerturbationJson(const PerturbationOptions& p) {
  return {{"odom_noise_translation", p.odom_noise_translation},
          {"odom_noise_translation_min", p.odom_noise_translation_min},
          {"odom_noise_rotation", p.odom_noise_rotation},
          {"odom_noise_rotation_min", p.odom_noise_rotation_min},
          {"motion_blur_kernel", p.motion_blur_kernel},
          {"seed", p.seed}};
}

// Per root: calibration and the two detectors (odometry H, external H).
struct RootContext {
  CalibrationBundle calibration;
  std::unique_ptr<Detector> odometry;
  std::unique_ptr<Detector> external;
};

}  // namespace

bool EvalOptions::Check(std::string* why) const {
  if (model_path.empty()) *why = "a model is required (--model)";
  else if (output_dir.empty()) *why = "an output folder is required (-o)";
  else if (split.empty()) *why = "the split must not be empty";
  else if (working_width < 0) *why = "working width must be >= 0";
  else if (tracking_width < 0) *why = "tracking width must be >= 0 (0 = the model's)";
  else if (!(min_travel_m >= 0)) *why = "min travel must be >= 0 m (0 = the model's)";
  else if (!(common_pair_travel_m >= 0)) *why = "common pair travel must be >= 0 m (0 = off)";
  else if (!(lost_fb_error >= 0)) *why = "lost fb error must be >= 0 px (0 = the detector's default)";
  else if (!(map_min_score < 1)) *why = "map min score must be < 1 (< 0 = the paper's 0.25)";
  else if (!(proposal_nms <= 1)) *why = "proposal NMS must be <= 1 (<= 0 = detection's 0.9)";
  else if (!map_overrides.Check(why)) return false;
  else if (yaw_refinement != "model" && yaw_refinement != "on" && yaw_refinement != "off")
    *why = "yaw refinement must be model, on or off, not '" + yaw_refinement + "'";
  else if (!perturbation.Check(why)) return false;
  else if (!metrics.Check(why)) return false;
  else if (!feature_homography.Check(why)) return false;
  else if (!diagnosis.Check(why)) return false;
  else return true;
  return false;
}

EvalReport RunEvalImpl(const std::vector<std::filesystem::path>& roots, const EvalOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("eval: " + why);
  if (roots.empty()) throw UsageError("eval: at least one dataset root is required");
  const auto run_start = Clock::now();

  const ObstacleModel model = ObstacleModel::Load(options.model_path);
  const std::vector<VariantSpec> specs = SelectVariants(options, model);
  DetectorOptions detector_options = DetectorOptions::FromModel(model);
  if (options.working_width > 0) detector_options.working_width = options.working_width;
  if (options.tracking_width > 0) detector_options.tracking_width = options.tracking_width;
  if (options.min_travel_m > 0) detector_options.pairing.min_travel_m = options.min_travel_m;
  if (options.refine_at_least_max_boxes) detector_options.proposals.refine_at_least_max_boxes = true;
  if (options.refine_best_direction) detector_options.proposals.refine_best_direction = true;
  if (options.large_boxes >= 0) detector_options.proposals.large_boxes = options.large_boxes;
  if (options.proposal_nms > 0) detector_options.proposals.beta = options.proposal_nms;
  options.far_floor.ApplyTo(&detector_options.far_floor);
  if (options.lost_fb_error > 0) detector_options.parallax.lost_fb_error = static_cast<float>(options.lost_fb_error);
  if (options.confidence_threshold >= 0) detector_options.confidence_threshold = options.confidence_threshold;
  if (options.yaw_refinement != "model") detector_options.yaw_refinement.enabled = options.yaw_refinement == "on";
  if (options.map_min_score >= 0) detector_options.map.min_score = static_cast<float>(options.map_min_score);
  options.map_overrides.ApplyTo(&detector_options.map);
  if (options.map_top_boxes >= 0) detector_options.map.top_boxes = options.map_top_boxes;
  PairingOptions common_pairing = detector_options.pairing;
  common_pairing.min_travel_m = options.common_pair_travel_m;
  detector_options.variant = ScoringVariant::kAR;  // scoring variants are chosen per call

  // Roots, sequences and the labelled frames to evaluate.
  std::vector<RootContext> root_contexts(roots.size());
  std::vector<OpenedSequence> sequences;
  std::vector<Job> all_jobs;
  for (size_t r = 0; r < roots.size(); ++r) {
    const DatasetSelection selection = ResolveDatasetPath(roots[r], options.split);
    const std::filesystem::path calib_path =
        options.calib_path.empty() ? selection.root / "calibration.yaml" : options.calib_path;
    root_contexts[r].calibration = CalibrationBundle::Read(calib_path);
    root_contexts[r].odometry = std::make_unique<Detector>(detector_options, root_contexts[r].calibration, model);
    DetectorOptions external_options = detector_options;
    external_options.homography_source = HomographySource::kExternal;
    root_contexts[r].external = std::make_unique<Detector>(external_options, root_contexts[r].calibration, model);
    const std::optional<ObstacleTypes> types = ObstacleTypes::ReadForRoot(selection.root, options.split);
    if (types) {
      Log().info("eval: obstacle types of {} sequences from {}", types->sequences(),
                 ObstacleTypes::PathFor(selection.root, options.split).string());
    }
    for (const SequenceId& id : selection.sequences) {
      if (id.split != options.split) continue;
      OpenedSequence opened{r, Sequence::Open(selection.root, id), std::nullopt};
      if (types) opened.label_types = types->Of(id.scene, id.seq);
      std::vector<std::optional<size_t>> common;
      if (options.common_pair_travel_m > 0) {
        std::vector<Rigid3> poses;
        for (const Frame& frame : opened.sequence.frames()) poses.push_back(frame.odometry.odom_from_base);
        common = PairSequence(poses, common_pairing);
      }
      for (size_t f = 0; f < opened.sequence.size(); ++f) {
        if (!opened.sequence.frames()[f].label_path) continue;
        if (!common.empty() && !common[f]) continue;  // no partner at the common travel
        all_jobs.push_back({sequences.size(), f});
      }
      sequences.push_back(std::move(opened));
    }
  }
  if (all_jobs.empty()) {
    throw Error("eval: no labelled frames in split '" + options.split + "' under " + roots.front().string() +
                (roots.size() > 1 ? " (and the other roots)" : ""));
  }
  const std::vector<Job> jobs = Subsample(all_jobs, options.max_frames);
  Log().info("eval: {} labelled frames ({} in the split{}), {} sequences, {} variant(s), min travel {} m, "
             "perturbation: {}",
             jobs.size(), all_jobs.size(),
             options.common_pair_travel_m > 0
                 ? " with a partner at " + FormatMetres(options.common_pair_travel_m) + " m"
                 : std::string(),
             sequences.size(), specs.size(), detector_options.pairing.min_travel_m, options.perturbation.Describe());

  std::vector<MetricsAccumulator> accumulators(specs.size(), MetricsAccumulator(options.metrics));
  std::vector<InstanceBreakdown> breakdowns(specs.size(), InstanceBreakdown(options.metrics));
  std::vector<size_t> with_geometry(specs.size(), 0);
  std::vector<double> score_ms(specs.size(), 0);
  std::vector<RoutingStats> routing(specs.size());
  ConfidenceSamples confidence_samples;
  const double tau_gc = detector_options.confidence_threshold;
  HomographyStats feature_stats;
  double inlier_ratio_sum = 0, feature_ms_sum = 0;
  double analysis_ms = 0, metrics_ms = 0;
  double prepare_ms = 0, tracking_ms = 0;  // parts of the analysis: Prepare() per frame, tracking per pair
  size_t frames_prepared = 0, pairs_tracked = 0;
  size_t frames_with_pair = 0;
  const bool any_feature = std::any_of(specs.begin(), specs.end(), [](const VariantSpec& s) { return s.feature_homography; });
  const bool any_odometry = std::any_of(specs.begin(), specs.end(), [](const VariantSpec& s) { return !s.feature_homography; });

  const size_t main_variant = MainVariant(specs, options);
  const size_t diagnosed = options.diagnose ? main_variant : specs.size();
  MissDiagnosis diagnosis(options.diagnosis, detector_options.map.min_score);
  DeviationSeparability separability;  // odometry analysis

  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  Progress progress("eval", jobs.size(), progress_options);
  size_t j = 0;
  while (j < jobs.size()) {
    // One sequence at a time, in frame order.
    const size_t seq_index = jobs[j].sequence;
    const Sequence& sequence = sequences[seq_index].sequence;
    const std::optional<LabelTypes>& label_types = sequences[seq_index].label_types;
    RootContext& root = root_contexts[sequences[seq_index].root];
    const Detector& detector = *root.odometry;
    std::vector<Rigid3> poses;
    for (const Frame& frame : sequence.frames()) poses.push_back(frame.odometry.odom_from_base);
    const auto pairs = PairSequence(poses, detector.options().pairing);
    std::map<size_t, std::pair<cv::Mat, FrameContext>> cache;  // input image (perturbed) and context
    auto get = [&](size_t f) -> const std::pair<cv::Mat, FrameContext>& {
      auto it = cache.find(f);
      if (it != cache.end()) return it->second;
      cv::Mat image = sequence.ReadImage(f);
      if (options.perturbation.HasBlur()) {
        image = ApplyMotionBlur(image, options.perturbation, FrameKey(sequence.frames()[f].name));
      }
      const auto prepare_start = Clock::now();
      FrameContext context = detector.Prepare(image, poses[f]);
      prepare_ms += MillisecondsSince(prepare_start);
      ++frames_prepared;
      return cache.emplace(f, std::make_pair(image, std::move(context))).first->second;
    };
    for (; j < jobs.size() && jobs[j].sequence == seq_index; ++j) {
      const size_t t = jobs[j].frame;
      const std::string& name = sequence.frames()[t].name;
      const cv::Mat label = *sequence.ReadLabel(t);
      const std::optional<size_t> s = pairs[t];
      const auto analysis_start = Clock::now();
      const FrameContext* previous = s ? &get(*s).second : nullptr;
      FrameContext current = get(t).second;
      if (s) {
        ++frames_with_pair;
        current.odom_from_base = PerturbOdometry(poses[*s], poses[t], options.perturbation, FrameKey(name));
      }
      std::optional<FrameAnalysis> analysis;
      if (any_odometry) {
        analysis = detector.Analyze(current, previous);
        if (analysis->has_pair) {
          tracking_ms += analysis->timings.tracking;
          ++pairs_tracked;
        }
        confidence_samples.Add(*analysis, tau_gc);
        separability.Add(*analysis, label);
      }
      analysis_ms += MillisecondsSince(analysis_start);

      // The baseline's H from feature matches between the two (perturbed) images.
      std::optional<FrameAnalysis> feature_analysis;
      if (any_feature) {
        const Eigen::Matrix3d* external = nullptr;
        FeatureHomographyResult fh;
        if (s) {
          const CalibrationBundle& calib = root.calibration;
          fh = EstimateHomographyFromFeatures(get(t).first, get(*s).first, options.feature_homography, &calib.camera,
                                              &calib.ground);
          ++feature_stats.attempts;
          feature_ms_sum += fh.milliseconds;
          if (fh.ok) {
            external = &fh.H;
            inlier_ratio_sum += fh.matches > 0 ? static_cast<double>(fh.inliers) / fh.matches : 0.0;
            const cv::Size size = get(t).first.size();
            const CameraModel camera = calib.camera.Scaled(static_cast<double>(size.width) / calib.camera.width);
            const Eigen::Matrix3d truth =
                GroundHomographyFromOdometry(camera.K(), poses[t], poses[*s], calib.base_from_camera, calib.ground);
            const cv::Mat region = FloorRegionMask(size, options.feature_homography, &calib.camera, &calib.ground);
            feature_stats.discrepancies_px.push_back(HomographyDiscrepancy(fh.H, truth, size, region, 16));
          } else {
            ++feature_stats.failures;
            Log().debug("eval: {}: feature homography failed: {}", name, fh.failure);
          }
        }
        feature_analysis = external != nullptr ? root.external->Analyze(current, previous, external)
                                               : root.external->Analyze(current, nullptr);
      }

      for (size_t v = 0; v < specs.size(); ++v) {
        const FrameAnalysis& a = specs[v].feature_homography ? *feature_analysis : *analysis;
        const auto score_start = Clock::now();
        const FrameResult result = detector.Score(a, specs[v].variant);
        score_ms[v] += MillisecondsSince(score_start);
        CountRouting(result, specs[v].variant, tau_gc, &routing[v]);
        with_geometry[v] += a.has_pair;
        const auto metrics_start = Clock::now();
        const FrameMetrics frame_metrics = MeasureFrame(result.probability, label, options.metrics);
        accumulators[v].Add(frame_metrics);
        metrics_ms += MillisecondsSince(metrics_start);
        breakdowns[v].AddFrame(result.probability, label, label_types ? &*label_types : nullptr, s.has_value(),
                               frame_metrics);
        if (v == diagnosed) diagnosis.AddFrame(result, label, name, label_types ? &*label_types : nullptr);
      }
      progress.Add(1, name);
      // Keep only frames a later partner can still need.
      while (!cache.empty() && cache.begin()->first + detector.options().pairing.max_lookback_frames < t) {
        cache.erase(cache.begin());
      }
    }
  }
  progress.Finish();

  EvalReport report;
  for (const auto& r : roots) report.roots.push_back(r.string());
  report.split = options.split;
  report.model = options.model_path.string();
  report.calibration = options.calib_path.empty() ? "<root>/calibration.yaml" : options.calib_path.string();
  report.mifp_rule = MifpRuleToString(options.metrics.mifp_rule);
  report.perturbation = options.perturbation.Describe();
  report.perturbation_json = PerturbationJson(options.perturbation);
  report.target_fpr = options.metrics.target_fpr;
  report.detector = {{"working_width", detector_options.working_width},
                     {"tracking_width", detector_options.tracking_width},
                     {"min_travel_m", detector_options.pairing.min_travel_m},
                     {"refine_at_least_max_boxes", detector_options.proposals.refine_at_least_max_boxes},
                     {"refine_best_direction", detector_options.proposals.refine_best_direction},
                     {"large_boxes", detector_options.proposals.large_boxes},
                     {"proposal_nms", detector_options.proposals.beta},
                     {"far_floor", detector_options.far_floor.enabled},
                     {"far_floor_scale", detector_options.far_floor.scale},
                     {"map", detect::MapNormalisationToString(detector_options.map.normalisation)},
                     {"map_floor", detector_options.map.normalisation_floor},
                     {"map_min_score", detector_options.map.min_score},
                     {"map_min_blob_share", detector_options.map.min_blob_share},
                     {"map_refinement", detect::MapRefinementToString(detector_options.map.refinement.method)},
                     {"map_refinement_gamma", detector_options.map.refinement.gamma},
                     {"map_refinement_min_weight", detector_options.map.refinement.min_weight},
                     {"map_refinement_smoothing", detector_options.map.refinement.smoothing},
                     {"map_top_boxes", detector_options.map.top_boxes},
                     {"map_crowd_limit", detector_options.map.crowd_limit},
                     {"plane_sweep", detector_options.map.plane_sweep.enabled},
                     {"geometry_proposals", detector_options.geometry_proposals.enabled},
                     {"yaw_refinement", detector_options.yaw_refinement.enabled}};
  report.frames = jobs.size();
  report.frames_with_pair = frames_with_pair;
  report.analysis_ms_mean = analysis_ms / jobs.size();
  report.prepare_ms_mean = frames_prepared > 0 ? prepare_ms / frames_prepared : 0;
  report.tracking_ms_mean = pairs_tracked > 0 ? tracking_ms / pairs_tracked : 0;
  report.confidence = confidence_samples.Finish(tau_gc);
  report.yaw_refinement = confidence_samples.FinishYaw(detector_options.yaw_refinement.enabled);
  if (any_odometry) report.deviation_separability = separability.ToJson();
  report.metrics_ms_mean = metrics_ms / (jobs.size() * std::max<size_t>(1, specs.size()));
  for (size_t v = 0; v < specs.size(); ++v) {
    VariantResult result;
    result.name = specs[v].name;
    result.slug = SlugOf(specs[v].name);
    result.description = specs[v].description;
    result.curve = accumulators[v].Curve();
    result.frames_with_geometry = with_geometry[v];
    result.score_ms_mean = score_ms[v] / jobs.size();
    result.routing = routing[v];
    SetOperatingPoint(&result, options.metrics.target_fpr);
    result.breakdown = breakdowns[v].Finish(result.operating_index);
    if (specs[v].feature_homography) {
      HomographyStats stats = feature_stats;
      const size_t ok = stats.attempts - stats.failures;
      double sum = 0;
      for (double d : stats.discrepancies_px) sum += d;
      stats.mean_discrepancy_px = ok > 0 ? sum / ok : 0;
      stats.median_discrepancy_px = Median(stats.discrepancies_px);
      stats.mean_inlier_ratio = ok > 0 ? inlier_ratio_sum / ok : 0;
      stats.mean_ms = stats.attempts > 0 ? feature_ms_sum / stats.attempts : 0;
      result.homography = stats;
    }
    report.variants.push_back(std::move(result));
  }
  report.breakdown_variant = specs[main_variant].name;
  if (!options.reference_roc.empty()) {
    report.reference_file = options.reference_roc.string();
    report.reference = ReadRocCsv(options.reference_roc);
  }
  if (diagnosed < specs.size()) {
    const DiagnosisSummary d = diagnosis.Finish(report.variants[diagnosed].operating.threshold);
    report.diagnosis = d.ToJson();
    report.diagnosis_variant = specs[diagnosed].name;
    report.diagnosis_table = specs[diagnosed].name + ": " + d.Table();
  }
  report.total_seconds = MillisecondsSince(run_start) / 1000.0;
  report.Write(options.output_dir);
  Log().info("eval: {} frames ({} with a pair) in {}; analysis {:.0f} ms/frame (prepare {:.1f} ms per image, "
             "tracking {:.1f} ms per pair); metrics {:.1f} ms/frame/variant; wrote {}",
             report.frames, report.frames_with_pair, FormatDuration(report.total_seconds), report.analysis_ms_mean,
             report.prepare_ms_mean, report.tracking_ms_mean, report.metrics_ms_mean,
             (options.output_dir / "report.json").string());
  return report;
}

}  // namespace org::eval
