#include "annotate/label_stats.h"

#include <cstdio>
#include <set>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/progress.h"

namespace org::annotate {

std::vector<SequenceId> SelectSequences(const std::filesystem::path& root, const SequenceFilter& filter) {
  std::vector<SequenceId> out;
  for (const SequenceId& id : Dataset::Open(root).Sequences(filter.split)) {
    if (!filter.scene.empty() && id.scene != filter.scene) continue;
    if (!filter.seq.empty() && id.seq != filter.seq) continue;
    out.push_back(id);
  }
  if (out.empty()) {
    throw Error(root.string() + ": no sequence matches split '" + filter.split + "', scene '" + filter.scene +
                "', seq '" + filter.seq + "' (empty = any)");
  }
  return out;
}

bool LabelStatsOptions::Check(std::string* why) const {
  if (root.empty()) {
    *why = "root: required (a dataset root)";
    return false;
  }
  return true;
}

size_t CountObstacleInstances(const cv::Mat& label) {
  cv::Mat mask = label > 1;
  cv::Mat components;
  const int n = cv::connectedComponents(mask, components, 8, CV_32S);
  return static_cast<size_t>(n - 1);
}

namespace {

void AddInto(const SequenceLabelStats& s, SequenceLabelStats* total) {
  total->frames += s.frames;
  total->labelled += s.labelled;
  for (int c = 0; c < 3; ++c) total->pixels[c] += s.pixels[c];
  total->instances += s.instances;
  total->obstacle_ids += s.obstacle_ids;
}

std::string Row(const std::string& name, const SequenceLabelStats& s) {
  const double all = static_cast<double>(s.pixels[0] + s.pixels[1] + s.pixels[2]);
  auto pct = [&](int c) { return all > 0 ? 100.0 * static_cast<double>(s.pixels[c]) / all : 0.0; };
  char line[256];
  std::snprintf(line, sizeof(line), "%-40s %6zu %8zu %11.1f%% %6.1f%% %8.1f%% %9zu %6zu\n", name.c_str(), s.frames,
                s.labelled, pct(0), pct(1), pct(2), s.instances, s.obstacle_ids);
  return line;
}

}  // namespace

std::string LabelStats::Table() const {
  char header[256];
  std::snprintf(header, sizeof(header), "%-40s %6s %8s %12s %7s %9s %9s %6s\n", "sequence", "frames", "labelled",
                "unlabelled", "floor", "obstacle", "instances", "ids");
  std::string out = header;
  for (const SequenceLabelStats& s : sequences) out += Row(s.id.ToString(), s);
  out += Row("total", total);
  return out;
}

LabelStats RunLabelStatsImpl(const LabelStatsOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw UsageError(why);
  LabelStats stats;
  const std::vector<SequenceId> ids = SelectSequences(options.root, options.filter);
  std::vector<Sequence> sequences;
  size_t total_labelled = 0;
  for (const SequenceId& id : ids) {
    sequences.push_back(Sequence::Open(options.root, id));
    total_labelled += sequences.back().NumLabelled();
  }
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  Progress progress("label stats", total_labelled, progress_options);
  for (const Sequence& seq : sequences) {
    SequenceLabelStats s;
    s.id = seq.id();
    s.frames = seq.size();
    for (size_t i = 0; i < seq.size(); ++i) {
      const std::optional<cv::Mat> label = seq.ReadLabel(i);
      if (!label) continue;
      s.labelled++;
      std::set<int> ids_in_frame;
      for (int y = 0; y < label->rows; ++y) {
        const uint8_t* row = label->ptr<uint8_t>(y);
        for (int x = 0; x < label->cols; ++x) {
          const uint8_t v = row[x];
          s.pixels[v == 0 ? 0 : v == 1 ? 1 : 2]++;
          if (v > 1) ids_in_frame.insert(v);
        }
      }
      s.obstacle_ids += ids_in_frame.size();
      s.instances += CountObstacleInstances(*label);
      progress.Add(1, seq.frames()[i].name);
    }
    AddInto(s, &stats.total);
    stats.sequences.push_back(s);
  }
  return stats;
}

}  // namespace org::annotate
