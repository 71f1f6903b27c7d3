#include "eval/proposal_recall.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>


#include "capture/dataset/sequence.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "detect/probability_map.h"
#include "detect/training_samples.h"
#include "eval/instance_breakdown.h"

namespace org::eval {
namespace {

constexpr const char* kHeader = "x,y,w,h,objectness";

}  // namespace

bool ProposalRecallOptions::Check(std::string* why) const {
  if (tops.empty() || ious.empty()) {
    *why = "proposal recall needs at least one top and one IoU";
    return false;
  }
  for (size_t j = 0; j < tops.size(); ++j) {
    if (tops[j] < 1 || (j > 0 && tops[j] <= tops[j - 1])) {
      *why = "proposal recall tops must be >= 1 and increasing, got " + std::to_string(tops[j]);
      return false;
    }
  }
  for (double t : ious) {
    if (!(t > 0 && t <= 1)) {
      *why = "proposal recall IoUs must be in (0, 1], got " + std::to_string(t);
      return false;
    }
  }
  if (!(small_area_1080p > 0)) {
    *why = "proposal recall small area must be > 0";
    return false;
  }
  return true;
}

std::vector<cv::Rect2f> ParseProposalsCsv(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw FormatError(file, 1, std::string("empty file, expected the header ") + kHeader);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kHeader) throw FormatError(file, 1, "expected the header " + std::string(kHeader) + ", got '" + line + "'");
  std::vector<cv::Rect2f> rows;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    double v[5];
    int n = 0;
    std::istringstream fields(line);
    std::string field;
    bool ok = true;
    while (std::getline(fields, field, ',')) {
      if (n == 5) {
        ok = false;
        break;
      }
      size_t used = 0;
      try {
        v[n] = std::stod(field, &used);
      } catch (const std::exception&) {
        ok = false;
        break;
      }
      if (used != field.size() || !std::isfinite(v[n])) {
        ok = false;
        break;
      }
      ++n;
    }
    if (!ok || n != 5) {
      throw FormatError(file, number, "expected five finite numbers x,y,w,h,objectness, got '" + line + "'");
    }
    if (v[2] < 0 || v[3] < 0) throw FormatError(file, number, "negative width or height in '" + line + "'");
    rows.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]),
                      static_cast<float>(v[3]));
  }
  return rows;
}

ProposalRecall::ProposalRecall(ProposalRecallOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError(why);
}

void ProposalRecall::Count(const std::string& group, const std::vector<bool>& found) {
  Counts& c = groups_[group];
  if (c.found.empty()) c.found.assign(found.size(), 0);
  ++c.instances;
  for (size_t k = 0; k < found.size(); ++k) c.found[k] += found[k];
}

void ProposalRecall::AddFrame(const cv::Mat& label, const std::vector<cv::Rect2f>& rows, const LabelTypes& types) {
  ORG_CHECK(label.type() == CV_8U) << "proposal recall: the label must be 8-bit";
  ++frames_;
  for (const char* g : {"all", "small", "large"}) groups_.try_emplace(g);
  const detect::ObstacleInstancesOfLabel instances = detect::LabelInstances(label);
  const int n = static_cast<int>(instances.boxes.size()) + 1;  // components, 0 the background
  const std::vector<int> majority =
      types.empty() ? std::vector<int>() : MajorityLabels(label, instances.components, n);
  const double small_area = options_.small_area_1080p * label.total() / (1920.0 * 1080.0);
  const size_t nt = options_.tops.size();
  for (int k = 1; k < n; ++k) {
    const cv::Rect2f box(instances.boxes[k - 1]);
    // best[j]: the best IoU among the first tops[j] rows.
    std::vector<double> best(nt, 0.0);
    double running = 0;
    size_t j = 0;
    for (size_t r = 0; r < rows.size() && j < nt; ++r) {
      while (j < nt && static_cast<int>(r) >= options_.tops[j]) best[j++] = running;
      if (j == nt) break;
      running = std::max(running, detect::BoxIoU(rows[r], box));
    }
    for (; j < nt; ++j) best[j] = running;
    std::vector<bool> found(options_.ious.size() * nt);
    for (size_t i = 0; i < options_.ious.size(); ++i) {
      for (size_t t = 0; t < nt; ++t) found[i * nt + t] = best[t] >= options_.ious[i];
    }
    Count("all", found);
    Count(instances.areas[k - 1] < small_area ? "small" : "large", found);
    if (!types.empty()) {
      const std::string type = TypeOfLabel(types, majority[k]);
      if (std::find(types_.begin(), types_.end(), type) == types_.end()) types_.push_back(type);
      Count("type " + type, found);
    }
  }
}

size_t ProposalRecall::Instances(const std::string& group) const {
  const auto it = groups_.find(group);
  return it == groups_.end() ? 0 : it->second.instances;
}

double ProposalRecall::Recall(const std::string& group, size_t i, size_t j) const {
  const auto it = groups_.find(group);
  if (it == groups_.end() || it->second.instances == 0) return 0.0;
  return static_cast<double>(it->second.found[i * options_.tops.size() + j]) / it->second.instances;
}

std::string ProposalRecall::Table() const {
  std::vector<std::string> groups = {"all", "small", "large"};
  for (const std::string& t : types_) groups.push_back("type " + t);
  std::ostringstream out;
  char cell[64];
  out << "proposal recall (%) over " << frames_ << " labelled frames: box IoU >= t among the first N rows\n";
  std::snprintf(cell, sizeof(cell), "%-16s %9s", "instances", "n");
  out << cell;
  for (double t : options_.ious) {
    for (int n : options_.tops) {
      std::snprintf(cell, sizeof(cell), " %5.2f@%-5d", t, n);
      out << cell;
    }
  }
  out << "\n";
  for (const std::string& g : groups) {
    const size_t n = Instances(g);
    std::snprintf(cell, sizeof(cell), "%-16s %9zu", g.c_str(), n);
    out << cell;
    for (size_t i = 0; i < options_.ious.size(); ++i) {
      for (size_t j = 0; j < options_.tops.size(); ++j) {
        if (n == 0) {
          std::snprintf(cell, sizeof(cell), " %11s", "-");
        } else {
          std::snprintf(cell, sizeof(cell), " %11.1f", 100.0 * Recall(g, i, j));
        }
        out << cell;
      }
    }
    out << "\n";
  }
  return out.str();
}

nlohmann::json ProposalRecall::Json() const {
  nlohmann::json j;
  j["frames"] = frames_;
  j["tops"] = options_.tops;
  j["ious"] = options_.ious;
  j["small_area_1080p"] = options_.small_area_1080p;
  nlohmann::json groups = nlohmann::json::object();
  for (const auto& [name, c] : groups_) {
    nlohmann::json g;
    g["instances"] = c.instances;
    nlohmann::json recall = nlohmann::json::array();
    for (size_t i = 0; i < options_.ious.size(); ++i) {
      for (size_t t = 0; t < options_.tops.size(); ++t) {
        recall.push_back({{"iou", options_.ious[i]},
                          {"top", options_.tops[t]},
                          {"found", c.instances ? c.found[i * options_.tops.size() + t] : 0},
                          {"recall", Recall(name, i, t)}});
      }
    }
    g["recall"] = recall;
    groups[name] = g;
  }
  j["groups"] = groups;
  return j;
}

ProposalRecallRun RunProposalRecall(const std::vector<std::filesystem::path>& roots, const std::string& split,
                                    const std::filesystem::path& proposals_dir, const ProposalRecallOptions& options,
                                    bool quiet) {
  ProposalRecallRun run{ProposalRecall(options)};
  for (const auto& input : roots) {
    const DatasetSelection selection = ResolveDatasetPath(input, split);
    std::map<std::string, std::optional<ObstacleTypes>> types_by_split;
    ProgressOptions progress_options;
    progress_options.quiet = quiet;
    Progress progress("proposal recall: sequences of " + selection.root.string(), selection.sequences.size(),
                      progress_options);
    for (const SequenceId& id : selection.sequences) {
      progress.Add(1, id.ToString());
      auto [it, inserted] = types_by_split.try_emplace(id.split);
      if (inserted) it->second = ObstacleTypes::ReadForRoot(selection.root, id.split);
      const LabelTypes types = it->second ? it->second->Of(id.scene, id.seq) : LabelTypes();
      const Sequence sequence = Sequence::Open(selection.root, id);
      const std::filesystem::path dir = proposals_dir / id.split / id.scene / id.seq;
      for (size_t i = 0; i < sequence.frames().size(); ++i) {
        const Frame& frame = sequence.frames()[i];
        if (!frame.label_path) continue;
        ++run.labelled_frames;
        const std::filesystem::path csv = dir / (frame.name + "_proposals.csv");
        if (!std::filesystem::exists(csv)) {
          ++run.missing_csv;
          continue;
        }
        const std::optional<cv::Mat> label = sequence.ReadLabel(i);
        run.recall.AddFrame(*label, ParseProposalsCsv(ReadTextFile(csv), csv.string()), types);
      }
    }
  }
  if (run.labelled_frames == 0) {
    throw Error("proposal recall: no labelled frames in the selected sequences (split '" + split + "')");
  }
  if (run.recall.frames() == 0) {
    throw Error("proposal recall: none of the " + std::to_string(run.labelled_frames) +
                " labelled frames has a <frame>_proposals.csv under " + proposals_dir.string() +
                "/<split>/<scene>/<seq>/ (run org detect ROOT -o " + proposals_dir.string() + " --proposals)");
  }
  return run;
}

}  // namespace org::eval
