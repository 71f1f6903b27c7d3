#include "eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace org::eval {
namespace {

// k(v): the number of thresholds strictly below v, i.e. P > t_i for i < k.
// A guess from the uniform grid, corrected against the exact doubles (so the
// result is the same as comparing with every threshold).
int ThresholdBin(double v, const std::vector<double>& thresholds, double step) {
  const int n = static_cast<int>(thresholds.size());
  int k = static_cast<int>(std::ceil(v / step));
  k = std::clamp(k, 0, n);
  while (k < n && thresholds[k] < v) ++k;
  while (k > 0 && thresholds[k - 1] >= v) --k;
  return k;
}

// Per pixel bin (-1 where label is 0: ignored by the instance metrics).
cv::Mat ThresholdBins(const cv::Mat& map32, const cv::Mat& label, const EvaluationOptions& options,
                      const std::vector<double>& thresholds, bool drop_unlabelled) {
  cv::Mat bins(map32.size(), CV_32S);
  for (int y = 0; y < map32.rows; ++y) {
    const float* m = map32.ptr<float>(y);
    const uint8_t* l = label.ptr<uint8_t>(y);
    int* b = bins.ptr<int>(y);
    for (int x = 0; x < map32.cols; ++x) {
      b[x] = (drop_unlabelled && l[x] == 0) ? -1 : ThresholdBin(m[x], thresholds, options.threshold_step);
    }
  }
  return bins;
}

void CheckInputs(const cv::Mat& map, const cv::Mat& label) {
  ORG_CHECK(!map.empty() && !label.empty()) << "empty probability map or label";
  ORG_CHECK(map.size() == label.size()) << "probability map " << map.cols << "x" << map.rows
                                        << " vs label " << label.cols << "x" << label.rows;
  ORG_CHECK(label.type() == CV_8UC1) << "label must be 8-bit single channel";
}

// GT obstacle components (8-connected, label > 1); returns their count.
int GtComponents(const cv::Mat& label, cv::Mat* ids, std::vector<int>* sizes) {
  cv::Mat obstacle = label > 1;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(obstacle, *ids, stats, centroids, 8, CV_32S);
  sizes->assign(n, 0);
  for (int c = 1; c < n; ++c) (*sizes)[c] = stats.at<int>(c, cv::CC_STAT_AREA);
  return n - 1;
}

// Union-find over pixels with per-root size and pixels on GT.
class BlobForest {
 public:
  explicit BlobForest(size_t n) : parent_(n, -1), size_(n, 0), on_gt_(n, 0) {}
  bool Added(int p) const { return parent_[p] >= 0; }
  int Find(int p) {
    while (parent_[p] != p) {
      parent_[p] = parent_[parent_[p]];
      p = parent_[p];
    }
    return p;
  }
  // A blob is a false instance when less than half of it lies on GT.
  bool IsFalse(int root) const { return 2 * on_gt_[root] < size_[root]; }
  void Add(int p, bool on_gt) {
    parent_[p] = p;
    size_[p] = 1;
    on_gt_[p] = on_gt ? 1 : 0;
  }
  // Merges the blobs of a and b; returns the change in the number of false blobs.
  int Union(int a, int b) {
    int ra = Find(a), rb = Find(b);
    if (ra == rb) return 0;
    const int before = IsFalse(ra) + IsFalse(rb);
    if (size_[ra] < size_[rb]) std::swap(ra, rb);
    parent_[rb] = ra;
    size_[ra] += size_[rb];
    on_gt_[ra] += on_gt_[rb];
    return static_cast<int>(IsFalse(ra)) - before;
  }

 private:
  std::vector<int> parent_, size_, on_gt_;
};

FrameInstanceCounts CountInstancesUnionFind(const cv::Mat& map32, const cv::Mat& label,
                                            const EvaluationOptions& options) {
  const std::vector<double> thresholds = options.Thresholds();
  const int n = static_cast<int>(thresholds.size());
  FrameInstanceCounts counts;
  counts.detected_gt.assign(n, 0);
  counts.false_instances.assign(n, 0);
  cv::Mat gt_ids;
  std::vector<int> gt_sizes;
  counts.gt_instances = GtComponents(label, &gt_ids, &gt_sizes);

  const cv::Mat bins = ThresholdBins(map32, label, options, thresholds, /*drop_unlabelled=*/true);
  const int width = map32.cols, height = map32.rows;
  // Counting sort of the predicted pixels by bin (bins 1..n).
  std::vector<int> start(n + 2, 0);
  for (int p = 0; p < width * height; ++p) {
    const int k = bins.ptr<int>()[p];
    if (k > 0) ++start[k + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> order(start[n + 1]);
  {
    std::vector<int> fill(start.begin(), start.end());
    for (int p = 0; p < width * height; ++p) {
      const int k = bins.ptr<int>()[p];
      if (k > 0) order[fill[k]++] = p;
    }
  }

  BlobForest forest(static_cast<size_t>(width) * height);
  std::vector<int> covered(gt_sizes.size(), 0);
  const int* gt = gt_ids.ptr<int>();
  int false_blobs = 0, detected = 0;
  // Thresholds from the highest down: at threshold i the prediction is bins > i.
  for (int k = n; k >= 1; --k) {
    for (int j = start[k]; j < start[k + 1]; ++j) {
      const int p = order[j];
      const int x = p % width, y = p / width;
      const int g = gt[p];
      forest.Add(p, g > 0);
      false_blobs += forest.IsFalse(p);
      if (g > 0 && 2 * ++covered[g] > gt_sizes[g] && 2 * (covered[g] - 1) <= gt_sizes[g]) ++detected;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= height) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx;
          if ((dx == 0 && dy == 0) || xx < 0 || xx >= width) continue;
          const int q = yy * width + xx;
          if (forest.Added(q)) false_blobs += forest.Union(p, q);
        }
      }
    }
    counts.detected_gt[k - 1] = detected;
    counts.false_instances[k - 1] = false_blobs;
  }
  return counts;
}

}  // namespace

std::string MifpRuleToString(MifpRule rule) { return rule == MifpRule::kPaper ? "paper" : "authors"; }

MifpRule MifpRuleFromString(const std::string& name) {
  if (name == "paper") return MifpRule::kPaper;
  if (name == "authors") return MifpRule::kAuthorsCode;
  throw UsageError("unknown MIFP rule '" + name + "': expected 'paper' or 'authors'");
}

bool EvaluationOptions::Check(std::string* why) const {
  if (num_thresholds < 2) {
    *why = "num_thresholds must be >= 2";
    return false;
  }
  if (!(threshold_step > 0)) {
    *why = "threshold_step must be > 0";
    return false;
  }
  if (!(target_fpr >= 0 && target_fpr <= 1)) {
    *why = "target_fpr must be in [0, 1]";
    return false;
  }
  return true;
}

std::vector<double> EvaluationOptions::Thresholds() const {
  std::vector<double> t(num_thresholds);
  for (int i = 0; i < num_thresholds; ++i) t[i] = threshold_step * i;
  return t;
}

cv::Mat MapAsFloat(const cv::Mat& map) {
  ORG_CHECK(map.channels() == 1) << "probability map must have one channel";
  cv::Mat out;
  switch (map.depth()) {
    case CV_32F: return map;
    case CV_64F: map.convertTo(out, CV_32F); return out;
    case CV_16U: map.convertTo(out, CV_32F, 1.0 / 65535.0); return out;
    case CV_8U: map.convertTo(out, CV_32F, 1.0 / 255.0); return out;
    default: ORG_CHECK(false) << "unsupported probability map depth " << map.depth();
  }
  return out;
}

FrameInstanceCounts CountInstances(const cv::Mat& map, const cv::Mat& label, const EvaluationOptions& options) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  CheckInputs(map, label);
  if (options.mifp_rule == MifpRule::kAuthorsCode) return CountInstancesPerThreshold(map, label, options);
  return CountInstancesUnionFind(MapAsFloat(map), label, options);
}

FrameInstanceCounts CountInstancesPerThreshold(const cv::Mat& map, const cv::Mat& label,
                                               const EvaluationOptions& options) {
  std::string why;
  ORG_CHECK(options.Check(&why)) << why;
  CheckInputs(map, label);
  const std::vector<double> thresholds = options.Thresholds();
  const int n = static_cast<int>(thresholds.size());
  FrameInstanceCounts counts;
  counts.detected_gt.assign(n, 0);
  counts.false_instances.assign(n, 0);
  cv::Mat gt_ids;
  std::vector<int> gt_sizes;
  counts.gt_instances = GtComponents(label, &gt_ids, &gt_sizes);
  const cv::Mat bins = ThresholdBins(MapAsFloat(map), label, options, thresholds, true);

  // Which bins occur: a threshold whose bin is empty predicts what the next one does.
  std::vector<char> occurs(n + 1, 0);
  cv::Mat any_predicted = bins > 0;
  for (int p = 0; p < bins.rows * bins.cols; ++p) {
    const int k = bins.ptr<int>()[p];
    if (k > 0) occurs[k] = 1;
  }
  const cv::Rect roi = cv::boundingRect(any_predicted);
  if (roi.area() == 0) return counts;
  const cv::Mat bins_roi = bins(roi), gt_roi = gt_ids(roi);

  cv::Mat blobs, stats, centroids;
  for (int i = n - 1; i >= 0; --i) {
    if (i + 1 <= n - 1 && !occurs[i + 1]) {  // same prediction as threshold i + 1
      counts.detected_gt[i] = counts.detected_gt[i + 1];
      counts.false_instances[i] = counts.false_instances[i + 1];
      continue;
    }
    const cv::Mat predicted = bins_roi > i;
    const int num_blobs = cv::connectedComponentsWithStats(predicted, blobs, stats, centroids, 8, CV_32S);
    std::vector<int> covered(gt_sizes.size(), 0), on_gt(num_blobs, 0);
    // Authors' rule: per blob, on-GT counts per image column.
    std::vector<std::vector<int>> column_on_gt;
    if (options.mifp_rule == MifpRule::kAuthorsCode) {
      column_on_gt.resize(num_blobs);
      for (int b = 1; b < num_blobs; ++b) column_on_gt[b].assign(stats.at<int>(b, cv::CC_STAT_WIDTH), 0);
    }
    for (int y = 0; y < roi.height; ++y) {
      const int* bl = blobs.ptr<int>(y);
      const int* g = gt_roi.ptr<int>(y);
      for (int x = 0; x < roi.width; ++x) {
        if (bl[x] == 0 || g[x] == 0) continue;
        ++covered[g[x]];
        ++on_gt[bl[x]];
        if (!column_on_gt.empty()) ++column_on_gt[bl[x]][x - stats.at<int>(bl[x], cv::CC_STAT_LEFT)];
      }
    }
    int detected = 0;
    for (size_t c = 1; c < gt_sizes.size(); ++c) detected += 2 * covered[c] > gt_sizes[c];
    int false_blobs = 0;
    for (int b = 1; b < num_blobs; ++b) {
      const int area = stats.at<int>(b, cv::CC_STAT_AREA);
      if (options.mifp_rule == MifpRule::kPaper) {
        false_blobs += 2 * on_gt[b] < area;
      } else {
        const int max_column = *std::max_element(column_on_gt[b].begin(), column_on_gt[b].end());
        false_blobs += 2 * max_column < area;  // every column's share < 0.5
      }
    }
    counts.detected_gt[i] = detected;
    counts.false_instances[i] = false_blobs;
  }
  return counts;
}

MetricsAccumulator::MetricsAccumulator(const EvaluationOptions& options) : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw UsageError("evaluation options: " + why);
  thresholds_ = options_.Thresholds();
  const size_t n = thresholds_.size();
  tp_.assign(n, 0);
  fp_.assign(n, 0);
  detected_.assign(n, 0);
  false_instances_.assign(n, 0);
}

FrameMetrics MeasureFrame(const cv::Mat& map, const cv::Mat& label, const EvaluationOptions& options) {
  CheckInputs(map, label);
  const cv::Mat map32 = MapAsFloat(map);
  const std::vector<double> thresholds = options.Thresholds();
  const int n = static_cast<int>(thresholds.size());
  // Histograms of the threshold bins of obstacle and floor pixels.
  std::vector<long long> obstacle_hist(n + 1, 0), floor_hist(n + 1, 0);
  for (int y = 0; y < map32.rows; ++y) {
    const float* m = map32.ptr<float>(y);
    const uint8_t* l = label.ptr<uint8_t>(y);
    for (int x = 0; x < map32.cols; ++x) {
      if (l[x] == 0) continue;
      const int k = ThresholdBin(m[x], thresholds, options.threshold_step);
      (l[x] >= 2 ? obstacle_hist : floor_hist)[k]++;
    }
  }
  FrameMetrics frame;
  frame.tp.assign(n, 0);
  frame.fp.assign(n, 0);
  long long tp = 0, fp = 0;
  for (int i = n - 1; i >= 0; --i) {  // predicted at i: bins > i
    tp += obstacle_hist[i + 1];
    fp += floor_hist[i + 1];
    frame.tp[i] = tp;
    frame.fp[i] = fp;
  }
  frame.obstacle_pixels = tp + obstacle_hist[0];
  frame.floor_pixels = fp + floor_hist[0];
  frame.instances = CountInstances(map32, label, options);
  return frame;
}

void MetricsAccumulator::AddFrame(const cv::Mat& map, const cv::Mat& label) {
  Add(MeasureFrame(map, label, options_));
}

void MetricsAccumulator::Add(const FrameMetrics& frame) {
  const size_t n = thresholds_.size();
  ORG_CHECK(frame.tp.size() == n && frame.fp.size() == n && frame.instances.detected_gt.size() == n &&
            frame.instances.false_instances.size() == n)
      << "frame metrics of " << frame.tp.size() << " thresholds added to an accumulator of " << n;
  for (size_t i = 0; i < n; ++i) {
    tp_[i] += frame.tp[i];
    fp_[i] += frame.fp[i];
    detected_[i] += frame.instances.detected_gt[i];
    false_instances_[i] += frame.instances.false_instances[i];
  }
  obstacle_pixels_ += frame.obstacle_pixels;
  floor_pixels_ += frame.floor_pixels;
  gt_instances_ += frame.instances.gt_instances;
  ++frames_;
}

RocCurve MetricsAccumulator::Curve() const {
  RocCurve curve;
  curve.frames = frames_;
  curve.obstacle_pixels = obstacle_pixels_;
  curve.floor_pixels = floor_pixels_;
  curve.gt_instances = gt_instances_;
  auto ratio = [](long long a, long long b) { return b > 0 ? static_cast<double>(a) / b : 0.0; };
  for (size_t i = 0; i < thresholds_.size(); ++i) {
    RocPoint p;
    p.threshold = thresholds_[i];
    p.tpr = ratio(tp_[i], obstacle_pixels_);
    p.fpr = ratio(fp_[i], floor_pixels_);
    p.itpr = ratio(detected_[i], gt_instances_);
    p.mifp = ratio(false_instances_[i], static_cast<long long>(frames_));
    curve.points.push_back(p);
  }
  return curve;
}

size_t OperatingPointIndex(const RocCurve& curve, double target_fpr) {
  ORG_CHECK(!curve.points.empty()) << "empty ROC curve";
  size_t best = 0;
  for (size_t i = 1; i < curve.points.size(); ++i) {
    if (std::abs(curve.points[i].fpr - target_fpr) < std::abs(curve.points[best].fpr - target_fpr)) best = i;
  }
  return best;
}

RocPoint OperatingPoint(const RocCurve& curve, double target_fpr) {
  return curve.points[OperatingPointIndex(curve, target_fpr)];
}

std::string RocCurveToCsv(const RocCurve& curve) {
  std::string out = "thresh,TPR,FPR,ITPR_IDR,MIFP_IFP\n";
  char line[160];
  for (const RocPoint& p : curve.points) {
    std::snprintf(line, sizeof(line), "%.3f,%.6f,%.6f,%.6f,%.6f\n", p.threshold, p.tpr, p.fpr, p.itpr, p.mifp);
    out += line;
  }
  return out;
}

void WriteRocCsv(const std::filesystem::path& path, const RocCurve& curve) {
  WriteFileAtomic(path, RocCurveToCsv(curve));
}

RocCurve ReadRocCsv(const std::filesystem::path& path) {
  std::istringstream in(ReadTextFile(path));
  std::string line;
  int line_number = 0;
  RocCurve curve;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line_number == 1) {
      if (line.rfind("thresh", 0) != 0) {
        throw FormatError(path.string(), 1, "expected the header 'thresh,TPR,FPR,ITPR_IDR,MIFP_IFP'");
      }
      continue;
    }
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    RocPoint p;
    std::string rest;
    if (!(row >> p.threshold >> p.tpr >> p.fpr >> p.itpr >> p.mifp) || (row >> rest)) {
      throw FormatError(path.string(), line_number, "expected 5 comma-separated numbers");
    }
    curve.points.push_back(p);
  }
  if (curve.points.empty()) throw FormatError(path.string(), line_number, "no data rows");
  return curve;
}

}  // namespace org::eval
