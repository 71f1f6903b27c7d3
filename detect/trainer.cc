#include "detect/trainer.h"

#include <chrono>
#include <iomanip>
#include <ostream>
#include <random>

#include <opencv2/imgproc.hpp>

#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"

namespace org::detect {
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

}  // namespace

bool TrainsGeometryForest(const BoxGeometry& geometry, double tau_gc) {
  return RouteBox(geometry, /*has_pair=*/true, ScoringVariant::kAGRPlusAR, tau_gc) == ScoredBy::kAGR;
}

bool TrainOptions::Check(std::string* why) const {
  if (!detector.Check(why) || !samples.Check(why) || !forest.Check(why)) return false;
  if (max_frames < 0) {
    if (why) *why = "max_frames must be >= 0";
    return false;
  }
  return true;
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
      detector = std::make_unique<Detector>(options.detector, CalibrationBundle::Read(job.root / "calibration.yaml"),
                                            ObstacleModel{});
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
        continue;
      }
      if (options.max_frames > 0 && set.frames_used >= static_cast<size_t>(options.max_frames)) break;
      const FrameContext& previous = context(*pairs[t]);
      const FrameContext& current = context(t);
      cv::Mat label = *sequence.ReadLabel(t);
      if (label.size() != current.bgr.size()) {
        cv::resize(label, label, current.bgr.size(), 0, 0, cv::INTER_NEAREST);
      }
      const ObstacleInstancesOfLabel instances = LabelInstances(label);
      const FrameAnalysis analysis = detector->Analyze(current, &previous, nullptr, &instances.boxes);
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
        set.has_geometry.push_back(TrainsGeometryForest(b.geometry, options.detector.confidence_threshold) ? 1 : 0);
      }
      ++set.frames_used;
      // Frames before the partner are not needed again.
      while (!cache.empty() && cache.begin()->first < *pairs[t]) cache.erase(cache.begin());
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
  model.info.working_width = options.detector.working_width;
  model.info.tracking_width = options.detector.tracking_width;
  model.info.min_travel_m = options.detector.pairing.min_travel_m;
  model.info.seed = options.seed;
  model.info.num_frames = set.frames_used;
  model.info.created = IsoTimestampUtc();
  model.info.edge_method = EdgeMethodName(options.detector.edges.method);
  model.info.edge_model = options.detector.edges.method == EdgeMethod::kStructuredForest
                              ? options.detector.edges.model_path
                              : std::string();
  model.info.notes = "sample target: " + SampleTargetToString(options.samples.target);
  model.info.proposal_kappa = options.detector.proposals.kappa;

  std::vector<std::string> names = {kForestAR, kForestAGR};
  if (options.variants) {
    names.push_back(kForestAGRNoHomographyError);
    names.push_back(kForestAGRNoDeviationAngle);
  }
  TrainSummary local;
  TrainSummary& s = summary ? *summary : local;
  s.sequences = set.sequences;
  s.labelled_frames = set.labelled_frames;
  s.frames_used = set.frames_used;
  s.frames_without_pair = set.frames_without_pair;
  s.samples_ar = set.all.num_samples();
  size_t positives = 0;
  for (float y : set.all.y) positives += y > 0 ? 1 : 0;
  s.positive_share = static_cast<double>(positives) / std::max<size_t>(1, s.samples_ar);
  const auto start = std::chrono::steady_clock::now();
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    NamedForest f;
    f.feature_indices = FeatureIndicesOf(name);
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

ObstacleModel TrainObstacleModel(const std::vector<std::filesystem::path>& roots, const TrainOptions& options,
                                 TrainSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  const TrainingSet set = CollectTrainingSet(roots, options);
  const double extract = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ObstacleModel model = TrainFromSet(set, options, summary);
  std::string joined;
  for (const auto& r : roots) joined += (joined.empty() ? "" : ";") + r.string();
  model.info.roots = joined;
  if (summary) summary->extract_seconds = extract;
  return model;
}

void PrintTrainSummary(const TrainSummary& s, std::ostream& out) {
  out << "sequences: " << s.sequences << ", labelled frames: " << s.labelled_frames << ", used: " << s.frames_used
      << " (without a partner frame: " << s.frames_without_pair << ")\n";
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
