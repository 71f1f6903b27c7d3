#include "detect/trainer.h"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <ostream>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"

namespace org::detect {

DetectorOptions TrainingDetectorDefaults() {
  DetectorOptions options;
  options.proposals.mirror_splits = options.max_proposals;
  // The pool of EdgeBoxes' NMS at 0.75, as the shipped forests were trained
  // on (detection's 0.9, DetectionProposalOptions, was measured at detection only).
  options.proposals.beta = ProposalOptions().beta;
  // Likewise the boxes and edges at the image border (detection's:
  // ProposalOptions::tighten_to_border, EdgeOptions::full_border_votes).
  // Forests retrained on detection's (scripts/train-default-model, same
  // seed) scored ITPR 77.7 / 73.2 / 69.4 against 80.3 / 76.2 / 68.6 for the
  // shipped ones on three validation renders (issue 14 note, session 17).
  options.proposals.tighten_to_border = false;
  options.edges.full_border_votes = false;
  options.far_floor.enabled = false;  // detection's finer far-floor boxes (far_floor_proposals.h); not in the shipped forests' pool
  options.confidence_threshold = 0;  // AGR scores every box with geometry (TrainOptions::agr_min_confidence)
  options.map.plane_sweep.enabled = false;  // training reads box scores, never the map (detection's default: on)
  return options;
}
namespace {

uint64_t HashString(const std::string& s, uint64_t seed) {
  uint64_t h = 1469598103934665603ULL ^ seed;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

RegressionData Project(const TrainingSet& set, const std::vector<int>& indices, bool geometry_only) {
  RegressionData d;
  d.num_features = static_cast<int>(indices.size());
  std::vector<float> row(indices.size());
  for (size_t i = 0; i < set.all.num_samples(); ++i) {
    if (geometry_only && !set.has_geometry[i]) continue;
    const float* x = set.all.Row(i);
    for (size_t k = 0; k < indices.size(); ++k) row[k] = x[indices[k]];
    d.Add(row.data(), set.all.y[i]);
  }
  return d;
}

// The frame's proposals that mining may add: eligible and not sampled.
HardNegativeCandidates MiningCandidates(const FrameAnalysis& analysis, const std::vector<cv::Rect>& proposal_boxes,
                                        const std::vector<size_t>& proposal_slot,
                                        const std::vector<TrainingSample>& samples, const cv::Mat& label,
                                        const TrainOptions& options) {
  std::vector<uint8_t> sampled(proposal_boxes.size(), 0);
  for (const TrainingSample& s : samples) {
    if (s.proposal >= 0) sampled[s.proposal] = 1;
  }
  const std::vector<uint8_t> eligible = HardNegativeEligible(proposal_boxes, label, options.samples);
  HardNegativeCandidates candidates;
  for (size_t i = 0; i < proposal_boxes.size(); ++i) {
    if (!eligible[i] || sampled[i]) continue;
    const ScoredBox& b = analysis.boxes[proposal_slot[i]];
    candidates.Add(b.features, TrainsGeometryForest(b.geometry, options.agr_min_confidence));
  }
  return candidates;
}

std::string MiningNote(const TrainOptions& options, const TrainSummary& s) {
  const HardNegativeReport& first = s.mining.front();
  const HardNegativeReport& last = s.mining.back();
  return "hard-negative mining: " + std::to_string(options.hard_negatives.rounds) + " round(s), " +
         std::to_string(options.hard_negatives.per_frame) + " per frame (AGR+AR scores); samples AR " +
         std::to_string(first.samples_ar_before) + " -> " + std::to_string(last.samples_ar_after) + ", AGR " +
         std::to_string(first.samples_agr_before) + " -> " + std::to_string(last.samples_agr_after);
}

}  // namespace

bool TrainsGeometryForest(const BoxGeometry& geometry, double min_confidence) {
  return RouteBox(geometry, /*has_pair=*/true, ScoringVariant::kAGRPlusAR, min_confidence) == ScoredBy::kAGR;
}

bool TrainOptions::Check(std::string* why) const {
  if (!detector.Check(why) || !samples.Check(why) || !hard_negatives.Check(why) || !forest.Check(why)) return false;
  if (max_frames < 0) {
    if (why) *why = "max_frames must be >= 0";
    return false;
  }
  if (!(agr_min_confidence >= 0)) {
    if (why) *why = "agr_min_confidence must be >= 0";
    return false;
  }
  for (int i : excluded_features) {
    if (i < 0 || i >= kNumBoxFeatures) {
      if (why) *why = "excluded feature index " + std::to_string(i) + " not in [0, " + std::to_string(kNumBoxFeatures) + ")";
      return false;
    }
  }
  if (ForestFeatures(kForestAR, excluded_features).empty()) {
    if (why) *why = "the excluded features leave the AR forest none";
    return false;
  }
  return true;
}

bool ReadsGroundFeatures(const std::vector<int>& excluded) {
  for (int i = kFirstGroundFeature; i <= kLastGroundFeature; ++i) {
    if (std::find(excluded.begin(), excluded.end(), i) == excluded.end()) return true;
  }
  return false;
}

std::vector<int> ForestFeatures(const std::string& forest_name, const std::vector<int>& excluded) {
  std::vector<int> indices = FeatureIndicesOf(forest_name);
  std::erase_if(indices, [&](int i) { return std::find(excluded.begin(), excluded.end(), i) != excluded.end(); });
  return indices;
}

TrainingSet CollectTrainingSet(const std::vector<std::filesystem::path>& roots, const TrainOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("train options: " + why);
  TrainingSet set;
  set.all.num_features = kNumBoxFeatures;

  // Count the labelled frames first, for the progress bar.
  struct Job {
    std::filesystem::path root;
    SequenceId id;
  };
  std::vector<Job> jobs;
  for (const auto& path : roots) {
    const DatasetSelection selection = ResolveDatasetPath(path, options.split);
    for (const SequenceId& id : selection.sequences) jobs.push_back({selection.root, id});
  }
  if (jobs.empty()) throw Error("no sequences of split '" + options.split + "' found under the given roots");

  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  Progress progress("train: sequences", jobs.size(), progress_options);
  std::filesystem::path current_root;
  std::unique_ptr<Detector> detector;
  for (const Job& job : jobs) {
    if (options.max_frames > 0 && set.frames_used >= static_cast<size_t>(options.max_frames)) break;
    if (!detector || job.root != current_root) {
      current_root = job.root;
      const std::filesystem::path calibration_path = job.root / "calibration.yaml";
      CalibrationBundle calibration = CalibrationBundle::Read(calibration_path);
      if (!calibration.has_ground && ReadsGroundFeatures(options.excluded_features)) {
        throw Error(calibration_path.string() + ": no ground plane, and the floor-position features (floor_distance, "
                    "floor_bearing, metric_width, metric_height) and the parallax height need one: run `org calib "
                    "ground`, or leave them out with --exclude-features");
      }
      detector = std::make_unique<Detector>(options.detector, std::move(calibration), ObstacleModel{});
    }
    const Sequence sequence = Sequence::Open(job.root, job.id);
    ++set.sequences;
    std::vector<Rigid3> poses;
    for (const Frame& f : sequence.frames()) poses.push_back(f.odometry.odom_from_base);
    const auto pairs = PairSequence(poses, options.detector.pairing);
    std::map<size_t, FrameContext> cache;
    auto context = [&](size_t i) -> const FrameContext& {
      auto it = cache.find(i);
      if (it == cache.end()) it = cache.emplace(i, detector->Prepare(sequence.ReadImage(i), poses[i])).first;
      return it->second;
    };
    for (size_t t = 0; t < sequence.size(); ++t) {
      if (!sequence.frames()[t].label_path) continue;
      ++set.labelled_frames;
      if (!pairs[t]) {
        ++set.frames_without_pair;
        if (!options.unpaired_frames) continue;
      }
      if (options.max_frames > 0 && set.frames_used >= static_cast<size_t>(options.max_frames)) break;
      const FrameContext* previous = pairs[t] ? &context(*pairs[t]) : nullptr;
      const FrameContext& current = context(t);
      cv::Mat label = *sequence.ReadLabel(t);
      if (label.size() != current.bgr.size()) {
        cv::resize(label, label, current.bgr.size(), 0, 0, cv::INTER_NEAREST);
      }
      const ObstacleInstancesOfLabel instances = LabelInstances(label);
      const FrameAnalysis analysis = detector->Analyze(current, previous, nullptr, &instances.boxes);
      std::vector<cv::Rect> proposal_boxes;
      std::vector<float> objectness;
      std::vector<size_t> proposal_slot, extra_slot(instances.boxes.size(), SIZE_MAX);
      for (size_t i = 0; i < analysis.boxes.size(); ++i) {
        const ScoredBox& b = analysis.boxes[i];
        if (b.extra_index >= 0) {
          extra_slot[b.extra_index] = i;
          continue;
        }
        proposal_boxes.push_back(b.work_box);
        objectness.push_back(b.objectness);
        proposal_slot.push_back(i);
      }
      std::mt19937_64 rng(HashString(sequence.frames()[t].name, options.seed));
      const auto samples = SelectTrainingSamples(proposal_boxes, objectness, label, options.samples, rng);
      for (const TrainingSample& s : samples) {
        const size_t slot = s.proposal >= 0 ? proposal_slot[s.proposal] : extra_slot[s.instance];
        if (slot == SIZE_MAX) continue;
        const ScoredBox& b = analysis.boxes[slot];
        set.all.Add(b.features.data(), s.target);
        set.has_geometry.push_back(TrainsGeometryForest(b.geometry, options.agr_min_confidence) ? 1 : 0);
      }
      if (options.hard_negatives.rounds > 0) {
        set.candidates.push_back(MiningCandidates(analysis, proposal_boxes, proposal_slot, samples, label, options));
      }
      ++set.frames_used;
      // Frames before the partner (or this frame, without one) are not needed again.
      const size_t oldest_needed = pairs[t] ? *pairs[t] : t;
      while (!cache.empty() && cache.begin()->first < oldest_needed) cache.erase(cache.begin());
    }
    progress.Add(1, std::to_string(set.all.num_samples()) + " samples");
  }
  progress.Finish();
  return set;
}

ObstacleModel TrainFromSet(const TrainingSet& set, const TrainOptions& options, TrainSummary* summary) {
  if (set.all.num_samples() == 0) {
    throw Error("no training samples: no labelled frame with a partner frame at least " +
                std::to_string(options.detector.pairing.min_travel_m) + " m away");
  }
  ObstacleModel model;
  options.detector.RecordIn(&model.info);
  model.info.seed = options.seed;
  model.info.agr_min_confidence = options.agr_min_confidence;
  model.info.num_frames = set.frames_used;
  model.info.created = IsoTimestampUtc();
  model.info.notes = "sample target: " + SampleTargetToString(options.samples.target);
  if (options.unpaired_frames) model.info.notes += "; unpaired frames train AR";
  if (!options.excluded_features.empty()) {
    model.info.notes += "; excluded features: " + BoxFeatureNamesOf(options.excluded_features);
  }

  std::vector<std::string> names = {kForestAR, kForestAGR};
  if (options.variants) {
    names.push_back(kForestAGRNoHomographyError);
    names.push_back(kForestAGRNoDeviationAngle);
  }
  TrainSummary local;
  TrainSummary& s = summary ? *summary : local;
  s.forests.clear();
  s.sequences = set.sequences;
  s.labelled_frames = set.labelled_frames;
  s.frames_used = set.frames_used;
  s.frames_without_pair = set.frames_without_pair;
  s.unpaired_frames = options.unpaired_frames;
  s.samples_ar = set.all.num_samples();
  size_t positives = 0;
  for (float y : set.all.y) positives += y > 0 ? 1 : 0;
  s.positive_share = static_cast<double>(positives) / std::max<size_t>(1, s.samples_ar);
  const auto start = std::chrono::steady_clock::now();
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    NamedForest f;
    f.feature_indices = ForestFeatures(name, options.excluded_features);
    const bool geometry = name != kForestAR;
    const RegressionData data = Project(set, f.feature_indices, geometry);
    if (geometry) s.samples_agr = data.num_samples();
    if (data.num_samples() == 0) throw Error("no samples with geometry for forest " + name);
    ForestOptions forest_options = options.forest;
    forest_options.seed = options.seed * 31 + k;
    if (!options.quiet) Log().info("train: forest {} on {} samples x {} features", name, data.num_samples(), data.num_features);
    f.forest = RegressionForest::Train(data, forest_options, &f.summary);
    s.forests.push_back({name, f.feature_indices, f.summary});
    model.SetForest(name, std::move(f));
  }
  s.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  model.info.num_samples_ar = s.samples_ar;
  model.info.num_samples_agr = s.samples_agr;
  return model;
}

ObstacleModel TrainWithHardNegatives(TrainingSet* set, const TrainOptions& options, TrainSummary* summary) {
  TrainSummary local;
  TrainSummary& s = summary ? *summary : local;
  ObstacleModel model = TrainFromSet(*set, options, &s);
  const HardNegativeOptions& mining = options.hard_negatives;
  if (mining.rounds == 0) return model;
  ORG_CHECK_EQ(set->candidates.size(), set->frames_used) << "mining needs the candidates of every used frame";
  s.hard_negatives_per_frame = mining.per_frame;
  s.forests_before_mining = s.forests;
  double train_seconds = s.train_seconds;
  for (int r = 1; r <= mining.rounds; ++r) {
    HardNegativeReport report;
    report.samples_ar_before = s.samples_ar;
    report.samples_agr_before = s.samples_agr;
    size_t open = 0;
    for (const HardNegativeCandidates& c : set->candidates) {
      for (uint8_t taken : c.sampled) open += taken ? 0 : 1;
    }
    if (!options.quiet) {
      Log().info("train: hard negatives, round {}/{}: scoring {} candidate boxes of {} frames", r, mining.rounds, open,
                 set->candidates.size());
    }
    const auto start = std::chrono::steady_clock::now();
    report.mined = MineHardNegatives(model, kForestAGR, mining.per_frame, &set->candidates, &set->all,
                                     &set->has_geometry);
    report.mining_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!options.quiet) {
      Log().info("train: hard negatives, round {}/{}: added {} ({} with geometry) from {} frames, mean score {:.3f}", r,
                 mining.rounds, report.mined.added, report.mined.added_geometry, report.mined.frames,
                 report.mined.mean_score);
    }
    model = TrainFromSet(*set, options, &s);  // leaves the mining fields as they are
    report.samples_ar_after = s.samples_ar;
    report.samples_agr_after = s.samples_agr;
    report.train_seconds = s.train_seconds;
    train_seconds += s.train_seconds;
    s.mining.push_back(report);
  }
  s.train_seconds = train_seconds;
  model.info.notes = model.info.notes.empty() ? MiningNote(options, s) : model.info.notes + "; " + MiningNote(options, s);
  return model;
}

ObstacleModel TrainObstacleModel(const std::vector<std::filesystem::path>& roots, const TrainOptions& options,
                                 TrainSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  TrainingSet set = CollectTrainingSet(roots, options);
  const double extract = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ObstacleModel model = TrainWithHardNegatives(&set, options, summary);
  std::string joined;
  for (const auto& r : roots) joined += (joined.empty() ? "" : ";") + r.string();
  model.info.roots = joined;
  if (summary) summary->extract_seconds = extract;
  return model;
}

namespace {

// The mining rounds and, per forest, samples and OOB MSE before / after.
void PrintMiningSummary(const TrainSummary& s, std::ostream& out) {
  out << "\nhard-negative mining: " << s.mining.size() << " round(s), " << s.hard_negatives_per_frame
      << " per frame\n";
  out << std::left << std::setw(8) << "round" << std::right << std::setw(10) << "added" << std::setw(12)
      << "w/ geometry" << std::setw(8) << "frames" << std::setw(12) << "mean score" << std::setw(20) << "AR samples"
      << std::setw(20) << "AGR samples" << std::setw(10) << "mine s" << std::setw(10) << "train s" << "\n";
  for (size_t r = 0; r < s.mining.size(); ++r) {
    const HardNegativeReport& m = s.mining[r];
    out << std::left << std::setw(8) << r + 1 << std::right << std::setw(10) << m.mined.added << std::setw(12)
        << m.mined.added_geometry << std::setw(8) << m.mined.frames << std::setw(12) << std::fixed
        << std::setprecision(3) << m.mined.mean_score << std::setw(20)
        << (std::to_string(m.samples_ar_before) + " -> " + std::to_string(m.samples_ar_after)) << std::setw(20)
        << (std::to_string(m.samples_agr_before) + " -> " + std::to_string(m.samples_agr_after)) << std::setw(10)
        << std::setprecision(1) << m.mining_seconds << std::setw(10) << m.train_seconds << "\n";
  }
  out << std::left << std::setw(26) << "forest" << std::right << std::setw(22) << "samples before/after"
      << std::setw(26) << "OOB MSE before/after" << "\n";
  for (const ForestReport& after : s.forests) {
    for (const ForestReport& before : s.forests_before_mining) {
      if (before.name != after.name) continue;
      std::ostringstream mse;
      mse << std::fixed << std::setprecision(5) << before.summary.oob_mse << " -> " << after.summary.oob_mse;
      out << std::left << std::setw(26) << after.name << std::right << std::setw(22)
          << (std::to_string(before.summary.num_samples) + " -> " + std::to_string(after.summary.num_samples))
          << std::setw(26) << mse.str() << "\n";
    }
  }
}

}  // namespace

void PrintTrainSummary(const TrainSummary& s, std::ostream& out) {
  out << "sequences: " << s.sequences << ", labelled frames: " << s.labelled_frames << ", used: " << s.frames_used
      << " (without a partner frame: " << s.frames_without_pair << (s.unpaired_frames ? ", used for AR" : ", skipped")
      << ")\n";
  out << "samples: " << s.samples_ar << " (AR), " << s.samples_agr << " with geometry (AGR); "
      << std::fixed << std::setprecision(1) << 100.0 * s.positive_share << "% with IoU target > 0\n";
  out << "time: features " << std::setprecision(1) << s.extract_seconds << " s, forests " << s.train_seconds
      << " s\n\n";
  out << std::left << std::setw(26) << "forest" << std::right << std::setw(10) << "samples" << std::setw(10)
      << "nodes" << std::setw(12) << "OOB MSE" << std::setw(12) << "OOB R^2" << "\n";
  for (const ForestReport& f : s.forests) {
    out << std::left << std::setw(26) << f.name << std::right << std::setw(10) << f.summary.num_samples
        << std::setw(10) << f.summary.total_nodes << std::setw(12) << std::setprecision(5) << f.summary.oob_mse
        << std::setw(12) << std::setprecision(3) << f.summary.oob_variance_explained << "\n";
  }
  if (!s.mining.empty()) PrintMiningSummary(s, out);
  out << "\nfeature importance (share of the squared-error decrease, %)\n";
  out << std::left << std::setw(22) << "feature" << std::right;
  for (const ForestReport& f : s.forests) out << std::setw(12) << f.name.substr(0, 11);
  out << "\n";
  for (int i = 0; i < kNumBoxFeatures; ++i) {
    out << std::left << std::setw(22) << BoxFeatureNames()[i] << std::right;
    for (const ForestReport& f : s.forests) {
      int pos = -1;
      for (size_t k = 0; k < f.feature_indices.size(); ++k) {
        if (f.feature_indices[k] == i) pos = static_cast<int>(k);
      }
      if (pos < 0) {
        out << std::setw(12) << "-";
      } else {
        out << std::setw(12) << std::setprecision(1) << 100.0 * f.summary.importance[pos];
      }
    }
    out << "\n";
  }
  out.unsetf(std::ios::floatfield);
}

int RunTrainImpl(const std::vector<std::filesystem::path>& roots, const std::filesystem::path& output,
                 const TrainOptions& options, std::ostream& out) {
  TrainSummary summary;
  ObstacleModel model = TrainObstacleModel(roots, options, &summary);
  if (!model.info.edge_model.empty()) {
    // Stored relative to the model's folder, so that the two files move together.
    const std::filesystem::path folder = std::filesystem::absolute(output).parent_path();
    const std::filesystem::path edges = std::filesystem::absolute(model.info.edge_model);
    const std::filesystem::path relative = edges.lexically_relative(folder);
    model.info.edge_model = relative.empty() ? edges.string() : relative.string();
  }
  model.Save(output);
  PrintTrainSummary(summary, out);
  out << "\nwrote " << output.string() << " (" << std::filesystem::file_size(output) / 1024 << " KiB)\n";
  return 0;
}

}  // namespace org::detect
