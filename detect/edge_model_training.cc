#include "detect/edge_model_training.h"

#include <ostream>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "capture/dataset/object_ids.h"
#include "capture/dataset/sequence.h"
#include "core/calibration_bundle.h"
#include "core/error.h"
#include "core/fixed_format.h"
#include "detect/detector.h"

namespace org::detect {

bool EdgeTrainingDataOptions::Check(std::string* why) const {
  std::ostringstream out;
  if (working_width < 0 || (working_width > 0 && working_width < 64)) out << "working width must be 0 or >= 64; ";
  if (every < 1) out << "every must be >= 1; ";
  if (max_frames < 0) out << "max frames must be >= 0; ";
  if (why) *why = out.str();
  return out.str().empty();
}

cv::Mat BoundaryTruthSegments(const cv::Mat& label, const cv::Mat& object_ids) {
  cv::Mat segments;
  if (!object_ids.empty()) {
    ORG_CHECK(object_ids.type() == CV_16U) << "object ids must be CV_16U";
    object_ids.convertTo(segments, CV_32S);
  } else {
    ORG_CHECK(label.type() == CV_8U) << "labels must be CV_8U";
    label.convertTo(segments, CV_32S);
  }
  return segments;
}


EdgeTrainingData LoadEdgeTrainingData(const std::vector<std::filesystem::path>& inputs,
                                      const EdgeTrainingDataOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("edge training data: " + why);
  struct Job {
    std::filesystem::path root;
    SequenceId id;
  };
  std::vector<Job> jobs;
  EdgeTrainingData data;
  for (const auto& path : inputs) {
    const DatasetSelection selection = ResolveDatasetPath(path, options.split);
    data.roots.push_back(selection.root.string());
    for (const SequenceId& id : selection.sequences) jobs.push_back({selection.root, id});
  }
  if (jobs.empty()) throw Error("no sequences of split '" + options.split + "' found under the given roots");
  Progress progress("train edges: sequences", jobs.size(), options.progress);
  for (const Job& job : jobs) {
    if (options.max_frames > 0 && data.frames.size() >= static_cast<size_t>(options.max_frames)) break;
    const Sequence sequence = Sequence::Open(job.root, job.id);
    int labelled = 0;
    for (size_t i = 0; i < sequence.size(); ++i) {
      if (!sequence.frames()[i].label_path) continue;
      if (labelled++ % options.every != 0) continue;
      if (options.max_frames > 0 && data.frames.size() >= static_cast<size_t>(options.max_frames)) break;
      const cv::Mat bgr = sequence.ReadImage(i);
      const cv::Mat label = *sequence.ReadLabel(i);
      cv::Mat ids;
      if (options.use_object_ids) {
        if (auto read = ReadObjectIds(sequence.paths(), sequence.frames()[i].number, bgr.size())) ids = *read;
      }
      const cv::Size size = WorkingSize(bgr.size(), options.working_width);
      cv::Mat small_bgr = bgr, small_label = label, small_ids = ids;
      if (size != bgr.size()) {
        cv::resize(bgr, small_bgr, size, 0, 0, cv::INTER_AREA);
        cv::resize(label, small_label, size, 0, 0, cv::INTER_NEAREST);
        if (!ids.empty()) cv::resize(ids, small_ids, size, 0, 0, cv::INTER_NEAREST);
      }
      data.with_object_ids += ids.empty() ? 0 : 1;
      data.frames.push_back(
          {ToForestInput(small_bgr), BoundaryTruthSegments(small_label, small_ids), small_label >= kLabelFirstObstacle});
    }
    progress.Add(1, std::to_string(data.frames.size()) + " frames");
  }
  if (data.frames.empty()) throw Error("no labelled frames found under the given roots (split '" + options.split + "')");
  return data;
}

int RunTrainEdgesImpl(const std::vector<std::filesystem::path>& inputs, const std::filesystem::path& output,
                      const EdgeTrainingDataOptions& data_options, const StructuredEdgeTrainOptions& train_options,
                      std::ostream& out) {
  std::string why;
  if (!train_options.Check(&why)) throw UsageError("train edges: " + why);
  const std::string name = output.filename().string();
  if (!(name.size() > 4 && (name.ends_with(".yml") || name.ends_with(".yml.gz") || name.ends_with(".yaml") ||
                            name.ends_with(".yaml.gz")))) {
    throw UsageError("train edges: output '" + output.string() + "' must end in .yml, .yml.gz, .yaml or .yaml.gz");
  }
  const EdgeTrainingData data = LoadEdgeTrainingData(inputs, data_options);
  StructuredEdgeTrainSummary summary;
  StructuredEdgeForest forest = TrainStructuredEdgeForest(data.frames, train_options, &summary, data_options.progress);
  forest.info.created = IsoTimestampUtc();
  for (size_t i = 0; i < data.roots.size(); ++i) forest.info.roots += (i ? ";" : "") + data.roots[i];
  forest.info.boundary_truth = data.with_object_ids == data.frames.size() ? "object ids"
                               : data.with_object_ids == 0                ? "labels"
                                                                          : "object ids and labels";
  forest.Save(output);
  out << "frames: " << summary.frames << " (boundary truth: " << forest.info.boundary_truth << "), "
      << summary.samples_per_tree << " samples per tree, " << FormatFixed(100.0 * summary.positive_share, 1)
      << "% with a boundary in the patch\n"
      << "trees: " << forest.options.trees << " (" << forest.options.trees_to_evaluate << " evaluated per patch), "
      << summary.nodes << " nodes, " << summary.leaves << " leaves\n"
      << "time: features " << FormatFixed(summary.extract_seconds, 1) << " s, trees "
      << FormatFixed(summary.train_seconds, 1) << " s\n"
      << "wrote " << output.string() << " (" << std::filesystem::file_size(output) / 1024 << " KiB)\n";
  return 0;
}

}  // namespace org::detect
