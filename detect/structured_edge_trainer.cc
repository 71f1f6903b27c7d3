#include "detect/structured_edge_trainer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/seed_mix.h"
#include "detect/random_draw.h"

namespace org::detect {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// One tree's training set: n samples of quantised features and inner-patch
// segmentations (relabelled 0..k-1 per patch).
struct TreeSamples {
  std::vector<int> feature_ids;         // the tree's features (sorted)
  std::vector<std::vector<float>> cuts; // per tree feature: increasing thresholds (code = #cuts <= value)
  std::vector<uint8_t> codes;           // n x feature_ids.size()
  std::vector<uint8_t> segments;        // n x inner^2
  size_t n = 0;
};

// Patch locations (top-left of the inner patch, on the stride grid) of one
// frame for one tree: positives first.
std::vector<cv::Point> SampleLocations(const cv::Mat& boundary, const cv::Mat& near_boundary, const cv::Mat& textured,
                                       const cv::Mat& near_obstacle, const StructuredEdgeTrainOptions& o,
                                       std::mt19937_64* rng) {
  const int inner = o.forest.inner_size, half = inner / 2, stride = o.forest.stride;
  const int max_y = boundary.rows - inner, max_x = boundary.cols - inner;
  std::vector<cv::Point> positives, obstacle_positives, far, far_textured;
  for (int cy = half; cy <= max_y + half; cy += stride) {
    const uint8_t* b = boundary.ptr<uint8_t>(cy);
    const uint8_t* nb = near_boundary.ptr<uint8_t>(cy);
    const uint8_t* tx = textured.ptr<uint8_t>(cy);
    const uint8_t* ob = near_obstacle.empty() ? nullptr : near_obstacle.ptr<uint8_t>(cy);
    for (int cx = half; cx <= max_x + half; cx += stride) {
      if (b[cx]) {
        (ob && ob[cx] ? obstacle_positives : positives).emplace_back(cx - half, cy - half);
      } else if (!nb[cx]) {
        far.emplace_back(cx - half, cy - half);
        if (tx[cx]) far_textured.emplace_back(cx - half, cy - half);
      }
    }
  }
  // Draws k more of `from` into `to` (and out of `from`).
  auto draw = [&](std::vector<cv::Point>& from, int k, std::vector<cv::Point>* to) {
    const std::vector<cv::Point> drawn = DrawWithoutReplacement(&from, k, *rng);
    to->insert(to->end(), drawn.begin(), drawn.end());
  };
  std::vector<cv::Point> out;
  const int total = o.positives_per_frame + o.negatives_per_frame;
  draw(obstacle_positives, static_cast<int>(std::lround(o.positives_per_frame * o.obstacle_positive_share)), &out);
  draw(positives, o.positives_per_frame - static_cast<int>(out.size()), &out);
  draw(obstacle_positives, o.positives_per_frame - static_cast<int>(out.size()), &out);
  const int textured_count = static_cast<int>(std::lround(o.negatives_per_frame * o.textured_negative_share));
  draw(far_textured, textured_count, &out);
  draw(far, total - static_cast<int>(out.size()), &out);
  draw(positives, total - static_cast<int>(out.size()), &out);  // frames with little background
  draw(obstacle_positives, total - static_cast<int>(out.size()), &out);
  return out;
}

// Strong-gradient pixels: above the 80th percentile of the grey gradient.
cv::Mat TexturedPixels(const cv::Mat& rgb) {
  cv::Mat grey, gx, gy, mag;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  cv::Sobel(grey, gy, CV_32F, 0, 1);
  cv::magnitude(gx, gy, mag);
  std::vector<float> values(mag.begin<float>(), mag.end<float>());
  const size_t k = values.size() * 8 / 10;
  std::nth_element(values.begin(), values.begin() + k, values.end());
  const float cut = std::max(values[k], 1e-3f);
  cv::Mat textured = mag > cut;
  return textured;
}

// Relabels a patch's segment ids to 0..k-1 in order of appearance.
void CopyPatchSegments(const cv::Mat& segments, cv::Point top_left, int inner, uint8_t* out) {
  std::array<int, 256> seen{};
  int count = 0;
  for (int c = 0; c < inner; ++c) {  // column-major, like the bins
    for (int r = 0; r < inner; ++r) {
      const int id = segments.at<int>(top_left.y + r, top_left.x + c);
      int k = 0;
      while (k < count && seen[k] != id) ++k;
      if (k == count && count < 255) seen[count++] = id;
      out[c * inner + r] = static_cast<uint8_t>(std::min(k, 254));
    }
  }
}

// Boundary bins of one inner patch (column-major): a pixel whose 4-neighbour
// inside the patch is another segment.
std::vector<uint16_t> PatchBoundary(const uint8_t* seg, int inner) {
  std::vector<uint16_t> bins;
  for (int c = 0; c < inner; ++c) {
    for (int r = 0; r < inner; ++r) {
      const uint8_t s = seg[c * inner + r];
      const bool edge = (r > 0 && seg[c * inner + r - 1] != s) || (r + 1 < inner && seg[c * inner + r + 1] != s) ||
                        (c > 0 && seg[(c - 1) * inner + r] != s) || (c + 1 < inner && seg[(c + 1) * inner + r] != s);
      if (edge) bins.push_back(static_cast<uint16_t>(c * inner + r));
    }
  }
  return bins;
}

// Grows one tree on its samples (depth-first).
class StructuredTreeBuilder {
 public:
  StructuredTreeBuilder(const TreeSamples& s, const StructuredEdgeTrainOptions& o, uint64_t seed)
      : samples_(s), options_(o), rng_(seed), inner2_(o.forest.inner_size * o.forest.inner_size) {
    const int f = static_cast<int>(s.feature_ids.size());
    split_features_ = o.split_features > 0 ? std::min(o.split_features, f)
                                           : std::max(1, static_cast<int>(std::lround(std::sqrt(f))));
  }

  StructuredEdgeTree Build() {
    std::vector<uint32_t> index(samples_.n);
    std::iota(index.begin(), index.end(), 0u);
    tree_.child.push_back(0);
    tree_.feature.push_back(0);
    tree_.threshold.push_back(0.f);
    tree_.boundary.emplace_back();
    struct Task {
      int node, depth;
      size_t begin, end;
    };
    std::vector<Task> stack = {{0, 0, 0, samples_.n}};
    while (!stack.empty()) {
      const Task task = stack.back();
      stack.pop_back();
      const size_t mid = Split(task.node, task.depth, index.data() + task.begin, task.end - task.begin);
      if (mid == 0) continue;
      const int left = tree_.child[task.node];
      stack.push_back({left + 1, task.depth + 1, task.begin + mid, task.end});
      stack.push_back({left, task.depth + 1, task.begin, task.begin + mid});
    }
    return std::move(tree_);
  }

 private:
  // Two classes from the structured labels; false when all samples agree
  // on every sampled pair. *representative: the sample nearest the mean.
  bool Discretize(const uint32_t* idx, size_t n, std::vector<uint8_t>* cls, uint32_t* representative) {
    const int m = options_.pair_samples;
    std::uniform_int_distribution<int> pixel(0, inner2_ - 1);
    std::vector<std::pair<int, int>> pairs;
    pairs.reserve(m);
    while (static_cast<int>(pairs.size()) < m) {
      const int a = pixel(rng_), b = pixel(rng_);
      if (a != b) pairs.emplace_back(a, b);
    }
    Eigen::MatrixXf z(n, m);
    for (size_t i = 0; i < n; ++i) {
      const uint8_t* seg = samples_.segments.data() + static_cast<size_t>(idx[i]) * inner2_;
      for (int k = 0; k < m; ++k) z(i, k) = seg[pairs[k].first] == seg[pairs[k].second] ? 1.f : 0.f;
    }
    const Eigen::RowVectorXf mean = z.colwise().mean();
    z.rowwise() -= mean;
    const Eigen::VectorXf sq = z.rowwise().squaredNorm();
    int best = 0;
    sq.minCoeff(&best);
    *representative = idx[best];
    if (sq.maxCoeff() < 1e-6f) return false;
    // First principal component by power iteration, from the column variances.
    Eigen::VectorXf v = z.colwise().squaredNorm().transpose();
    if (v.norm() < 1e-9f) return false;
    v.normalize();
    for (int it = 0; it < 25; ++it) {
      Eigen::VectorXf next = z.transpose() * (z * v);
      const float norm = next.norm();
      if (norm < 1e-12f) return false;
      next /= norm;
      const bool converged = (next - v).squaredNorm() < 1e-8f;
      v = next;
      if (converged) break;
    }
    const Eigen::VectorXf projection = z * v;
    cls->resize(n);
    size_t ones = 0;
    for (size_t i = 0; i < n; ++i) {
      (*cls)[i] = projection[i] < 0.f ? 1 : 0;
      ones += (*cls)[i];
    }
    return ones > 0 && ones < n;
  }

  // Makes `node` a leaf, or splits it: returns the number of samples sent
  // left (the index range is partitioned), 0 for a leaf.
  size_t Split(int node, int depth, uint32_t* idx, size_t n) {
    std::vector<uint8_t> cls;
    uint32_t representative = idx[0];
    const bool can_split = depth < options_.max_depth && n >= 2 * static_cast<size_t>(options_.min_child);
    const bool two_classes = Discretize(idx, n, &cls, &representative);
    if (!can_split || !two_classes) return MakeLeaf(node, representative);
    int best_feature = -1, best_code = 0;
    double best_gain = 1e-9;
    const size_t f_count = samples_.feature_ids.size();
    std::uniform_int_distribution<size_t> pick(0, f_count - 1);
    std::array<std::array<uint32_t, 2>, 256> hist;
    size_t total1 = 0;
    for (uint8_t c : cls) total1 += c;
    const double parent = Gini(n - total1, total1);
    for (int trial = 0; trial < split_features_; ++trial) {
      const size_t f = pick(rng_);
      for (auto& h : hist) h = {0, 0};
      for (size_t i = 0; i < n; ++i) ++hist[samples_.codes[static_cast<size_t>(idx[i]) * f_count + f]][cls[i]];
      size_t l0 = 0, l1 = 0;
      const int cuts = static_cast<int>(samples_.cuts[f].size());
      for (int code = 1; code <= cuts; ++code) {  // left: codes < code
        l0 += hist[code - 1][0];
        l1 += hist[code - 1][1];
        const size_t nl = l0 + l1, nr = n - nl;
        if (nl < static_cast<size_t>(options_.min_child)) continue;
        if (nr < static_cast<size_t>(options_.min_child)) break;
        const double gain = parent - (nl * Gini(l0, l1) + nr * Gini((n - total1) - l0, total1 - l1)) / n;
        if (gain > best_gain) {
          best_gain = gain;
          best_feature = static_cast<int>(f);
          best_code = code;
        }
      }
    }
    if (best_feature < 0) return MakeLeaf(node, representative);
    const size_t f = static_cast<size_t>(best_feature);
    uint32_t* middle = std::partition(idx, idx + n, [&](uint32_t s) {
      return samples_.codes[static_cast<size_t>(s) * f_count + f] < best_code;
    });
    const int left = static_cast<int>(tree_.child.size());
    tree_.child[node] = left;
    tree_.feature[node] = samples_.feature_ids[f];
    tree_.threshold[node] = samples_.cuts[f][best_code - 1];
    for (int k = 0; k < 2; ++k) {
      tree_.child.push_back(0);
      tree_.feature.push_back(0);
      tree_.threshold.push_back(0.f);
      tree_.boundary.emplace_back();
    }
    return static_cast<size_t>(middle - idx);
  }

  static double Gini(size_t a, size_t b) {
    const double n = static_cast<double>(a + b);
    if (n == 0) return 0;
    const double pa = a / n, pb = b / n;
    return 1.0 - pa * pa - pb * pb;
  }

  size_t MakeLeaf(int node, uint32_t representative) {
    tree_.boundary[node] =
        PatchBoundary(samples_.segments.data() + static_cast<size_t>(representative) * inner2_, options_.forest.inner_size);
    return 0;
  }

  const TreeSamples& samples_;
  const StructuredEdgeTrainOptions& options_;
  std::mt19937_64 rng_;
  int inner2_;
  int split_features_ = 1;
  StructuredEdgeTree tree_;
};

// Increasing cut values at the quantiles of `values` (at most 255).
std::vector<float> QuantileCuts(std::vector<float> values) {
  std::sort(values.begin(), values.end());
  std::vector<float> cuts;
  if (values.empty()) return cuts;
  for (int q = 1; q < 64; ++q) {
    const float v = values[std::min(values.size() - 1, values.size() * q / 64)];
    if (cuts.empty() || v > cuts.back()) cuts.push_back(v);
  }
  return cuts;
}

uint8_t Quantise(const std::vector<float>& cuts, float v) {
  return static_cast<uint8_t>(std::upper_bound(cuts.begin(), cuts.end(), v) - cuts.begin());
}

}  // namespace

bool StructuredEdgeTrainOptions::Check(std::string* why) const {
  std::ostringstream out;
  std::string forest_why;
  if (!forest.Check(&forest_why)) out << forest_why;
  if (positives_per_frame < 0 || negatives_per_frame < 0 || positives_per_frame + negatives_per_frame < 1) {
    out << "positives and negatives per frame must be >= 0 with a positive sum; ";
  }
  if (!(textured_negative_share >= 0 && textured_negative_share <= 1)) out << "textured_negative_share must be in [0, 1]; ";
  if (!(obstacle_positive_share >= 0 && obstacle_positive_share <= 1)) out << "obstacle_positive_share must be in [0, 1]; ";
  if (!(feature_fraction > 0 && feature_fraction <= 1)) out << "feature_fraction must be in (0, 1]; ";
  if (split_features < 0) out << "split_features must be >= 0; ";
  if (max_depth < 1) out << "max_depth must be >= 1; ";
  if (min_child < 1) out << "min_child must be >= 1; ";
  if (pair_samples < 8 || pair_samples > 4096) out << "pair_samples must be 8..4096; ";
  if (quantile_frames < 1) out << "quantile_frames must be >= 1; ";
  if (why) *why = out.str();
  return out.str().empty();
}

cv::Mat SegmentBoundaries(const cv::Mat& segments) {
  ORG_CHECK(segments.type() == CV_32S) << "segments must be CV_32S";
  cv::Mat b(segments.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < segments.rows; ++y) {
    const int* s = segments.ptr<int>(y);
    const int* below = y + 1 < segments.rows ? segments.ptr<int>(y + 1) : nullptr;
    uint8_t* out = b.ptr<uint8_t>(y);
    uint8_t* out_below = below ? b.ptr<uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < segments.cols; ++x) {
      if (x + 1 < segments.cols && s[x + 1] != s[x]) out[x] = out[x + 1] = 255;
      if (below && below[x] != s[x]) out[x] = out_below[x] = 255;
    }
  }
  return b;
}

StructuredEdgeForest TrainStructuredEdgeForest(const std::vector<EdgeTrainingFrame>& frames,
                                               const StructuredEdgeTrainOptions& options,
                                               StructuredEdgeTrainSummary* summary, const ProgressOptions& progress) {
  std::string why;
  if (!options.Check(&why)) throw UsageError("edge training options: " + why);
  if (frames.empty()) throw UsageError("edge training: no training frames");
  const StructuredEdgeOptions& fo = options.forest;
  const int inner = fo.inner_size, inner2 = inner * inner;
  for (size_t i = 0; i < frames.size(); ++i) {
    const EdgeTrainingFrame& f = frames[i];
    ORG_CHECK(f.rgb.type() == CV_32FC3 && f.segments.type() == CV_32S && f.rgb.size() == f.segments.size())
        << "training frame " << i << ": needs CV_32FC3 RGB and CV_32S segments of one size";
    ORG_CHECK(f.obstacles.empty() || (f.obstacles.type() == CV_8U && f.obstacles.size() == f.rgb.size()))
        << "training frame " << i << ": obstacles must be CV_8U of the image's size";
    if (f.rgb.rows < fo.patch_size || f.rgb.cols < fo.patch_size) {
      throw UsageError("edge training: frame " + std::to_string(i) + " is smaller than one patch");
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const int trees = fo.trees;
  const size_t per_frame = static_cast<size_t>(options.positives_per_frame + options.negatives_per_frame);
  const int all_features = fo.NumFeatures();
  const int per_tree = std::max(1, static_cast<int>(std::lround(all_features * options.feature_fraction)));

  std::vector<TreeSamples> samples(trees);
  for (int t = 0; t < trees; ++t) {
    std::vector<int> ids(all_features);
    std::iota(ids.begin(), ids.end(), 0);
    std::mt19937_64 rng(MixSeed(options.seed * 7919ULL + t));
    std::shuffle(ids.begin(), ids.end(), rng);
    ids.resize(per_tree);
    std::sort(ids.begin(), ids.end());
    samples[t].feature_ids = std::move(ids);
    samples[t].n = per_frame * frames.size();
    samples[t].codes.assign(samples[t].n * per_tree, 0);
    samples[t].segments.assign(samples[t].n * inner2, 0);
  }
  // Per frame and tree: locations, then features. The cuts come from the
  // first quantile_frames frames' raw values.
  const size_t qframes = std::min(frames.size(), static_cast<size_t>(options.quantile_frames));
  std::vector<std::vector<std::vector<float>>> raw(trees, std::vector<std::vector<float>>(per_tree));
  std::vector<size_t> positives(frames.size(), 0);
  auto extract = [&](size_t fi, bool quantile_pass) {
    const EdgeTrainingFrame& frame = frames[fi];
    const EdgeChannels channels = ComputeEdgeChannels(frame.rgb, fo);
    const PatchFeatureIndex index(fo, channels.regular.cols);
    const cv::Mat boundary = SegmentBoundaries(frame.segments);
    cv::Mat near;
    cv::dilate(boundary, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    const cv::Mat textured = TexturedPixels(frame.rgb);
    cv::Mat near_obstacle;
    if (!frame.obstacles.empty()) cv::dilate(frame.obstacles, near_obstacle, cv::Mat());
    for (int t = 0; t < trees; ++t) {
      std::mt19937_64 rng(MixSeed(MixSeed(options.seed + 1000003ULL * t) + fi));
      const std::vector<cv::Point> where = SampleLocations(boundary, near, textured, near_obstacle, options, &rng);
      TreeSamples& s = samples[t];
      for (size_t k = 0; k < per_frame; ++k) {
        const size_t row = fi * per_frame + k;
        // A frame with too few locations repeats its first ones.
        const cv::Point p = where.empty() ? cv::Point(0, 0) : where[k % where.size()];
        const int cr = p.y / fo.shrink, cc = p.x / fo.shrink;
        if (quantile_pass) {
          for (int j = 0; j < per_tree; ++j) raw[t][j].push_back(index.Value(channels, cr, cc, s.feature_ids[j]));
          continue;
        }
        uint8_t* codes = s.codes.data() + row * per_tree;
        for (int j = 0; j < per_tree; ++j) codes[j] = Quantise(s.cuts[j], index.Value(channels, cr, cc, s.feature_ids[j]));
        uint8_t* seg = s.segments.data() + row * inner2;
        CopyPatchSegments(frame.segments, p, inner, seg);
        if (t == 0) positives[fi] += std::any_of(seg, seg + inner2, [&](uint8_t v) { return v != seg[0]; });
      }
    }
  };
  for (size_t fi = 0; fi < qframes; ++fi) extract(fi, true);
  for (int t = 0; t < trees; ++t) {
    samples[t].cuts.resize(per_tree);
    tbb::parallel_for(0, per_tree, [&](int j) {
      samples[t].cuts[j] = QuantileCuts(std::move(raw[t][j]));
    });
  }
  raw.clear();
  {
    Progress bar("edge features", frames.size(), progress);
    tbb::parallel_for(size_t{0}, frames.size(), [&](size_t fi) {
      extract(fi, false);
      bar.Add();
    });
  }
  const double extract_seconds = SecondsSince(start);
  const auto train_start = std::chrono::steady_clock::now();
  StructuredEdgeForest forest;
  forest.options = fo;
  forest.trees.resize(trees);
  {
    Progress bar("edge trees", trees, progress);
    tbb::parallel_for(0, trees, [&](int t) {
      StructuredTreeBuilder builder(samples[t], options, MixSeed(options.seed * 104729ULL + t + 17));
      forest.trees[t] = builder.Build();
      bar.Add();
    });
  }
  forest.info.frames = frames.size();
  forest.info.samples_per_tree = per_frame * frames.size();
  forest.info.seed = options.seed;
  if (summary) {
    summary->frames = frames.size();
    summary->samples_per_tree = per_frame * frames.size();
    summary->nodes = forest.TotalNodes();
    summary->leaves = forest.TotalLeaves();
    summary->positive_share =
        static_cast<double>(std::accumulate(positives.begin(), positives.end(), size_t{0})) / (per_frame * frames.size());
    summary->extract_seconds = extract_seconds;
    summary->train_seconds = SecondsSince(train_start);
  }
  return forest;
}

}  // namespace org::detect
