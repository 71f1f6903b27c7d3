#include "eval/instance_breakdown.h"

#include <algorithm>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "eval/miss_diagnosis.h"

namespace org::eval {
namespace {

nlohmann::json GroupJson(const InstanceGroup& g, const char* key) {
  return {{key, g.name}, {"instances", g.instances}, {"found", g.found}, {"itpr", g.Itpr()}};
}

nlohmann::json FrameGroupJson(const FrameGroup& g) {
  return {{"frames", g.frames},     {"gt_instances", g.gt_instances}, {"itpr", g.point.itpr},
          {"mifp", g.point.mifp},   {"tpr", g.point.tpr},             {"fpr", g.point.fpr}};
}

FrameGroup GroupOf(const MetricsAccumulator& pool, const char* name, size_t threshold_index) {
  const RocCurve curve = pool.Curve();
  FrameGroup g;
  g.name = name;
  g.frames = curve.frames;
  g.gt_instances = curve.gt_instances;
  g.point = curve.points[threshold_index];
  return g;
}

constexpr int kNameWidth = 25;

// "12.34", or "-" for a rate over an empty group.
std::string Percent(double rate, bool defined) {
  if (!defined) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << 100 * rate;
  return out.str();
}

void GroupRows(std::ostringstream& out, const char* title, const std::vector<InstanceGroup>& groups) {
  out << std::left << std::setw(kNameWidth) << title << std::right << std::setw(10) << "instances" << std::setw(8)
      << "found" << std::setw(9) << "ITPR %" << "\n";
  for (const InstanceGroup& g : groups) {
    out << std::left << std::setw(kNameWidth) << ("  " + g.name) << std::right << std::setw(10) << g.instances
        << std::setw(8) << g.found << std::setw(9) << Percent(g.Itpr(), g.instances > 0) << "\n";
  }
}

}  // namespace

std::vector<int> MajorityLabels(const cv::Mat& label, const cv::Mat& ids, int n) {
  ORG_CHECK(label.type() == CV_8UC1 && ids.type() == CV_32SC1 && label.size() == ids.size())
      << "majority labels: an 8-bit label and CV_32S component ids of its size";
  std::vector<std::map<int, int>> counts(std::max(n, 1));
  for (int y = 0; y < label.rows; ++y) {
    const uint8_t* l = label.ptr<uint8_t>(y);
    const int* c = ids.ptr<int>(y);
    for (int x = 0; x < label.cols; ++x) {
      if (c[x] <= 0) continue;
      ORG_CHECK(c[x] < n) << "component id " << c[x] << " of " << n;
      ++counts[c[x]][l[x]];
    }
  }
  std::vector<int> majority(counts.size(), 0);
  for (size_t k = 1; k < counts.size(); ++k) {
    int best = 0;
    for (const auto& [value, count] : counts[k]) {  // by increasing value: ties keep the smaller
      if (count > best) {
        best = count;
        majority[k] = value;
      }
    }
  }
  return majority;
}

InstanceBreakdown::InstanceBreakdown(const EvaluationOptions& options)
    : options_(options), thresholds_(options.Thresholds()), paired_(options), unpaired_(options) {}

int InstanceBreakdown::TypeIndex(const std::string& name) {
  if (name == kUnknownObstacleType) return -1;
  const auto it = std::find(type_names_.begin(), type_names_.end(), name);
  if (it != type_names_.end()) return static_cast<int>(it - type_names_.begin());
  type_names_.push_back(name);
  return static_cast<int>(type_names_.size()) - 1;
}

void InstanceBreakdown::AddFrame(const cv::Mat& map, const cv::Mat& label, const LabelTypes* types, bool paired) {
  AddFrame(map, label, types, paired, MeasureFrame(map, label, options_));
}

void InstanceBreakdown::AddFrame(const cv::Mat& map, const cv::Mat& label, const LabelTypes* types, bool paired,
                                 const FrameMetrics& metrics) {
  ORG_CHECK(!map.empty() && label.type() == CV_8UC1 && map.size() == label.size())
      << "instance breakdown: an 8-bit label of the map's size";
  const cv::Mat map32 = MapAsFloat(map);
  cv::Mat ids;
  const int n = cv::connectedComponents(label > 1, ids, 8, CV_32S);  // the GT components of evaluation.h
  ORG_CHECK_EQ(n - 1, metrics.instances.gt_instances) << "instance breakdown: metrics of another frame";
  std::vector<std::vector<float>> values(n);
  for (int y = 0; y < map32.rows; ++y) {
    const float* m = map32.ptr<float>(y);
    const int* c = ids.ptr<int>(y);
    for (int x = 0; x < map32.cols; ++x) {
      if (c[x] > 0) values[c[x]].push_back(m[x]);
    }
  }
  const std::vector<int> majority = MajorityLabels(label, ids, n);
  has_types_ = has_types_ || types != nullptr;
  for (int k = 1; k < n; ++k) {
    std::vector<float>& v = values[k];
    const size_t rank = v.size() / 2;  // found at t iff more than half exceed t: iff this value does
    std::nth_element(v.begin(), v.begin() + rank, v.end(), std::greater<float>());
    Instance instance;
    instance.decisive = v[rank];
    instance.area_px = static_cast<int>(v.size());
    instance.type = types != nullptr ? TypeIndex(TypeOfLabel(*types, majority[k])) : -1;
    instances_.push_back(instance);
  }
  (paired ? paired_ : unpaired_).Add(metrics);
}

BreakdownSummary InstanceBreakdown::Finish(size_t threshold_index) const {
  ORG_CHECK(threshold_index < thresholds_.size())
      << "instance breakdown: threshold index " << threshold_index << " of " << thresholds_.size();
  BreakdownSummary s;
  s.threshold_index = threshold_index;
  s.threshold = thresholds_[threshold_index];
  s.has_types = has_types_;
  std::vector<InstanceGroup> types(type_names_.size() + 1);  // the last: unknown
  for (size_t k = 0; k < type_names_.size(); ++k) types[k].name = type_names_[k];
  types.back().name = kUnknownObstacleType;
  s.by_size.resize(kSizeBinNames.size());
  for (size_t b = 0; b < kSizeBinNames.size(); ++b) s.by_size[b].name = kSizeBinNames[b];
  for (const Instance& instance : instances_) {
    const bool found = static_cast<double>(instance.decisive) > s.threshold;  // P > t, as evaluation.h
    InstanceGroup& type = instance.type >= 0 ? types[instance.type] : types.back();
    InstanceGroup& size = s.by_size[SizeBin(instance.area_px)];
    ++type.instances;
    ++size.instances;
    type.found += found;
    size.found += found;
  }
  if (has_types_) {
    std::sort(types.begin(), types.end() - 1,
              [](const InstanceGroup& a, const InstanceGroup& b) { return a.name < b.name; });
    if (types.back().instances == 0) types.pop_back();
    s.by_type = std::move(types);
  }
  s.paired = GroupOf(paired_, "paired", threshold_index);
  s.unpaired = GroupOf(unpaired_, "unpaired", threshold_index);
  return s;
}

nlohmann::json BreakdownSummary::ToJson() const {
  nlohmann::json j;
  if (has_types) {
    j["by_type"] = nlohmann::json::array();
    for (const InstanceGroup& g : by_type) j["by_type"].push_back(GroupJson(g, "type"));
  }
  j["by_size"] = nlohmann::json::array();
  for (const InstanceGroup& g : by_size) j["by_size"].push_back(GroupJson(g, "size"));
  j["paired"] = FrameGroupJson(paired);
  j["unpaired"] = FrameGroupJson(unpaired);
  return j;
}

std::string BreakdownSummary::Table() const {
  std::ostringstream out;
  if (has_types) GroupRows(out, "ITPR by obstacle type", by_type);
  GroupRows(out, "ITPR by size (label px)", by_size);
  out << std::left << std::setw(kNameWidth) << "frames" << std::right << std::setw(10) << "frames" << std::setw(11)
      << "instances" << std::setw(9) << "ITPR %" << std::setw(8) << "MIFP" << std::setw(8) << "TPR %"
      << std::setw(8) << "FPR %" << "\n";
  for (const FrameGroup* g : {&paired, &unpaired}) {
    const bool any = g->frames > 0;
    std::ostringstream mifp;
    mifp << std::fixed << std::setprecision(2) << g->point.mifp;
    out << std::left << std::setw(kNameWidth) << (g == &paired ? "  with a partner" : "  without a partner")
        << std::right << std::setw(10) << g->frames << std::setw(11) << g->gt_instances << std::setw(9)
        << Percent(g->point.itpr, g->gt_instances > 0) << std::setw(8) << (any ? mifp.str() : "-") << std::setw(8)
        << Percent(g->point.tpr, any) << std::setw(8) << Percent(g->point.fpr, any) << "\n";
  }
  return out.str();
}

}  // namespace org::eval
