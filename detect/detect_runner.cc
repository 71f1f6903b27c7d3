#include "detect/detect_runner.h"

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/quantile.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/stopwatch.h"

namespace org::detect {
namespace {

// Every field of StageTimings with its detections.jsonl key and its row
// in the bench's table: the one list the JSON, the table and the bench's
// per-stage medians walk.
struct TimedStage {
  const char* key;
  const char* label;
  double StageTimings::*field;
};
constexpr std::array<TimedStage, 15> kTimedStages = {{
    {"prepare", "prepare (resize, pyramid)", &StageTimings::prepare},
    {"edges", "edges", &StageTimings::edges},
    {"edge_points", "edge points", &StageTimings::edge_points},
    {"proposals", "proposals", &StageTimings::proposals},
    {"far_floor", "far-floor proposals", &StageTimings::far_floor},
    {"tracking", "tracking (LK fwd+bwd)", &StageTimings::tracking},
    {"parallax", "parallax", &StageTimings::parallax},
    {"plane_sweep", "plane sweep", &StageTimings::plane_sweep},
    {"features", "features", &StageTimings::features},
    {"scoring", "scoring (forests)", &StageTimings::scoring},
    {"relocalisation", "relocalisation", &StageTimings::relocalisation},
    {"thin_boxes", "thin boxes", &StageTimings::thin_boxes},
    {"map", "map", &StageTimings::map},
    {"instances", "instances", &StageTimings::instances},
    {"total", "total", &StageTimings::total},
}};

nlohmann::json Vec2(const Eigen::Vector2d& v) { return nlohmann::json::array({v.x(), v.y()}); }

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

bool DetectRunOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (model_path.empty()) return fail("--model is required");
  if (output_dir.empty()) return fail("-o/--output is required");
  if (working_width < 0) return fail("--working-width must be >= 0");
  if (tracking_width < 0) return fail("--tracking-width must be >= 0");
  if (!(mask_threshold >= 0 && mask_threshold < 1)) return fail("--mask-threshold must be in [0, 1)");
  if (min_travel_m < 0) return fail("--min-travel must be >= 0");
  if (max_frames < 0) return fail("--max-frames must be >= 0");
  if (!(proposal_nms <= 1)) return fail("--proposal-nms must be <= 1 (<= 0 = detection's 0.9)");
  return map.Check(why);
}

cv::Mat MakeOverlay(const cv::Mat& bgr, const FrameResult& result, const cv::Mat& label) {
  cv::Mat overlay = bgr.clone();
  if (!label.empty()) {
    cv::Mat colour(bgr.size(), CV_8UC3, cv::Scalar(0, 0, 0));
    cv::Mat painted(bgr.size(), CV_8U, cv::Scalar(0));
    const cv::Mat pred = result.mask > 0;
    const cv::Mat obstacle = label >= 2;
    const cv::Mat floor = label == 1;
    colour.setTo(cv::Scalar(0, 200, 0), pred & obstacle);   // TP green
    colour.setTo(cv::Scalar(0, 0, 230), pred & floor);      // FP red
    colour.setTo(cv::Scalar(230, 60, 0), ~pred & obstacle); // FN blue
    painted = (pred & (obstacle | floor)) | (~pred & obstacle);
    cv::Mat blended;
    cv::addWeighted(bgr, 0.45, colour, 0.55, 0, blended);
    blended.copyTo(overlay, painted);
  } else {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(result.mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    const int thickness = std::max(1, bgr.cols / 640);
    cv::drawContours(overlay, contours, -1, cv::Scalar(0, 255, 255), thickness);
  }
  for (const ObstacleInstance& inst : result.instances) {
    const int thickness = std::max(1, bgr.cols / 640);
    cv::rectangle(overlay, inst.box, cv::Scalar(0, 255, 255), thickness);
    std::ostringstream text;
    text << std::fixed << std::setprecision(2) << inst.score;
    if (inst.footprint_valid) text << " " << std::setprecision(2) << inst.distance_m << "m";
    cv::putText(overlay, text.str(), inst.box.tl() + cv::Point(0, -3), cv::FONT_HERSHEY_SIMPLEX,
                0.4 * thickness, cv::Scalar(0, 255, 255), thickness);
  }
  return overlay;
}

std::string ProposalsCsv(const FrameResult& result, cv::Size full_size, const ProposalRankingOptions& ranking) {
  const std::vector<RankedProposal> proposals = RankProposals(result.boxes, ranking);
  const cv::Rect2f image(0, 0, static_cast<float>(full_size.width), static_cast<float>(full_size.height));
  std::ostringstream out;
  out << "x,y,w,h,objectness\n" << std::fixed;
  for (const RankedProposal& p : proposals) {
    const cv::Rect2f r = p.box->box & image;
    out << std::setprecision(1) << r.x << "," << r.y << "," << r.width << "," << r.height << ","
        << std::setprecision(6) << p.value << "\n";
  }
  return out.str();
}

std::string FrameResultJson(const FrameResult& r, const std::string& root, const std::string& sequence,
                            const std::string& frame, size_t index) {
  nlohmann::json j;
  j["root"] = root;
  j["sequence"] = sequence;
  j["frame"] = frame;
  j["index"] = index;
  j["has_pair"] = r.has_pair;
  // The odometry step's yaw correction from the tracks (rad), null when none was applied.
  j["yaw_correction_rad"] = r.yaw.applied ? nlohmann::json(r.yaw.correction) : nlohmann::json(nullptr);
  nlohmann::json& timings = j["timings_ms"];
  for (const TimedStage& stage : kTimedStages) timings[stage.key] = r.timings.*stage.field;
  nlohmann::json obstacles = nlohmann::json::array();
  for (const ObstacleInstance& inst : r.instances) {
    nlohmann::json o;
    o["box"] = {inst.box.x, inst.box.y, inst.box.width, inst.box.height};
    o["score"] = inst.score;
    o["mean_probability"] = inst.mean_probability;
    o["area_px"] = inst.area_px;
    o["footprint_valid"] = inst.footprint_valid;
    if (inst.footprint_valid) {
      o["centre_base_m"] = Vec2(inst.centre_in_base);
      o["distance_m"] = inst.distance_m;
      o["bottom_edge_base_m"] = {Vec2(inst.bottom_left_in_base), Vec2(inst.bottom_right_in_base)};
      nlohmann::json fp = nlohmann::json::array();
      for (const auto& p : inst.footprint_in_base) fp.push_back(Vec2(p));
      o["footprint_base_m"] = fp;
    }
    obstacles.push_back(o);
  }
  j["obstacles"] = obstacles;
  return j.dump();
}

void DetectRunSummary::Print(std::ostream& out) const {
  out << "detected " << frames << " frames of " << sequences << " sequences (" << frames_with_pair
      << " with a partner frame): " << instances << " obstacle instances\n";
  out << "time per frame: mean " << std::fixed << std::setprecision(1) << mean_ms << " ms, max " << max_ms
      << " ms\n";
  if (yaw_corrected > 0) {
    out << "yaw refinement: " << yaw_corrected << " of " << frames_with_pair << " steps corrected, |correction| median "
        << std::setprecision(2) << 1e3 * yaw_correction_abs_median << " mrad, max " << 1e3 * yaw_correction_abs_max
        << " mrad (the odometry's heading error per step, if the calibration is right)\n";
  }
  if (labelled_frames > 0) {
    const double tpr = obstacle_pixels ? 100.0 * tp / obstacle_pixels : 0;
    const double fpr = floor_pixels ? 100.0 * fp / floor_pixels : 0;
    out << "labelled frames: " << labelled_frames << "; at the mask threshold pixel TPR " << std::setprecision(2)
        << tpr << "%, FPR " << fpr << "% (run org eval for the full ROC)\n";
  }
  out.unsetf(std::ios::floatfield);
}

DetectRunSummary RunDetectImpl(const std::vector<std::filesystem::path>& inputs, const DetectRunOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError(why);
  const ObstacleModel model = ObstacleModel::Load(options.model_path);
  DetectorOptions detector_options = DetectorOptions::FromModel(model);
  if (options.working_width > 0) detector_options.working_width = options.working_width;
  if (options.tracking_width > 0) detector_options.tracking_width = options.tracking_width;
  if (options.min_travel_m > 0) detector_options.pairing.min_travel_m = options.min_travel_m;
  detector_options.instances.mask_threshold = options.mask_threshold;
  options.map.ApplyTo(&detector_options.map);
  detector_options.variant = ScoringVariantFromString(options.variant);
  if (options.relocalise >= 0) detector_options.relocalisation.count = options.relocalise;
  if (options.trims >= 0) detector_options.relocalisation.trim_count = options.trims;
  if (options.thin_boxes >= 0) detector_options.thin_boxes.count = options.thin_boxes;
  if (options.proposal_nms > 0) detector_options.proposals.beta = options.proposal_nms;
  options.far_floor.ApplyTo(&detector_options.far_floor);
  ProposalRankingOptions ranking;
  ranking.order = options.proposal_order;
  ranking.relocalised_weight = detector_options.relocalisation.rank_weight;

  DetectRunSummary summary;
  std::string jsonl;
  const std::filesystem::path jsonl_path = options.output_dir / "detections.jsonl";
  std::vector<double> times;
  std::vector<double> yaw_corrections;  // |rad| of the applied ones
  for (const auto& input : inputs) {
    const DatasetSelection selection = ResolveDatasetPath(input, options.split);
    const std::filesystem::path calib_path =
        options.calib_path.empty() ? selection.root / "calibration.yaml" : options.calib_path;
    const Detector detector(detector_options, CalibrationBundle::Read(calib_path), model);
    for (const SequenceId& id : selection.sequences) {
      const Sequence sequence = Sequence::Open(selection.root, id);
      ++summary.sequences;
      const std::filesystem::path out_dir = options.output_dir / id.split / id.scene / id.seq;
      size_t done = 0;
      detector.DetectSequence(
          sequence,
          [&](size_t i, const FrameResult& r) {
            if (options.max_frames > 0 && done >= static_cast<size_t>(options.max_frames)) return;
            ++done;
            const Frame& frame = sequence.frames()[i];
            ++summary.frames;
            summary.frames_with_pair += r.has_pair ? 1 : 0;
            if (r.yaw.applied) yaw_corrections.push_back(std::abs(r.yaw.correction));
            summary.instances += r.instances.size();
            times.push_back(r.timings.total);
            const std::optional<cv::Mat> label = sequence.ReadLabel(i);
            if (label) {
              ++summary.labelled_frames;
              const cv::Mat pred = r.mask > 0;
              summary.tp += cv::countNonZero(pred & (*label >= 2));
              summary.fp += cv::countNonZero(pred & (*label == 1));
              summary.fn += cv::countNonZero(~pred & (*label >= 2));
              summary.obstacle_pixels += cv::countNonZero(*label >= 2);
              summary.floor_pixels += cv::countNonZero(*label == 1);
            }
            if (options.write_images) {
              cv::Mat prob16;
              r.probability.convertTo(prob16, CV_16U, 65535.0);
              WriteImageAtomic(out_dir / (frame.name + "_prob.png"), prob16);
              WriteImageAtomic(out_dir / (frame.name + "_mask.png"), r.mask);
              WriteImageAtomic(out_dir / (frame.name + "_overlay.png"),
                               MakeOverlay(sequence.ReadImage(i), r, label ? *label : cv::Mat()));
            }
            if (options.write_proposals) {
              WriteFileAtomic(out_dir / (frame.name + "_proposals.csv"),
                              ProposalsCsv(r, r.probability.size(), ranking));
            }
            jsonl += FrameResultJson(r, selection.root.string(), id.ToString(), frame.name, i) + "\n";
          },
          options.quiet);
      WriteFileAtomic(jsonl_path, jsonl);  // after each sequence, so an interrupted run keeps its lines
    }
  }
  WriteFileAtomic(jsonl_path, jsonl);
  if (!yaw_corrections.empty()) {
    summary.yaw_corrected = yaw_corrections.size();
    summary.yaw_correction_abs_max = *std::max_element(yaw_corrections.begin(), yaw_corrections.end());
    summary.yaw_correction_abs_median = Median(yaw_corrections);
  }
  if (!times.empty()) {
    double sum = 0;
    for (double t : times) sum += t;
    summary.mean_ms = sum / times.size();
    summary.max_ms = *std::max_element(times.begin(), times.end());
  }
  return summary;
}

void BenchResult::Print(std::ostream& out) const {
  out << "org bench: one " << image_size.width << "x" << image_size.height << " frame pair, working size "
      << work_size.width << "x" << work_size.height << ", " << edge_points << " edge points, " << proposals
      << " proposals; median of " << repeats << " runs (ms):\n";
  for (const TimedStage& stage : kTimedStages) {
    out << "  " << std::left << std::setw(28) << stage.label << std::right << std::fixed << std::setprecision(1)
        << std::setw(9) << median.*stage.field << "\n";
  }
  if (concurrent_branches) {
    out << "(proposals and far-floor proposals ran beside tracking, parallax and plane sweep: their times\n"
           " overlap, and the total is the wall time; --sequential runs them one after the other)\n";
  }
  out << "peak memory (ru_maxrss): " << std::setprecision(1) << peak_rss_mb << " MB\n";
  out.unsetf(std::ios::floatfield);
}

BenchResult RunBenchImpl(const Detector& detector, const cv::Mat& bgr_s, const Rigid3& odom_from_base_s,
                         const cv::Mat& bgr_t, const Rigid3& odom_from_base_t, int repeats) {
  ORG_CHECK_GE(repeats, 1);
  using Clock = SteadyClock;
  BenchResult result;
  result.repeats = repeats;
  result.image_size = bgr_t.size();
  result.concurrent_branches = detector.options().concurrent_branches;
  const FrameContext previous = detector.Prepare(bgr_s, odom_from_base_s);
  std::vector<std::vector<double>> stages(kTimedStages.size());
  for (int k = 0; k <= repeats; ++k) {
    const auto start = Clock::now();
    const FrameContext current = detector.Prepare(bgr_t, odom_from_base_t);
    const double prepare = MillisecondsSince(start);
    const FrameAnalysis analysis = detector.Analyze(current, &previous);
    FrameResult r = detector.Score(analysis, detector.options().variant);
    r.timings.prepare = prepare;
    r.timings.total += prepare;
    if (k == 0) {  // warm-up
      result.work_size = analysis.work_size;
      result.proposals = analysis.boxes.size();
      result.edge_points = analysis.edge_points.size();
      continue;
    }
    for (size_t s = 0; s < kTimedStages.size(); ++s) stages[s].push_back(r.timings.*kTimedStages[s].field);
  }
  for (size_t s = 0; s < kTimedStages.size(); ++s) result.median.*kTimedStages[s].field = Median(stages[s]);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  result.peak_rss_mb = usage.ru_maxrss / 1024.0;
  return result;
}

}  // namespace org::detect
