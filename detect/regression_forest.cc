#include "detect/regression_forest.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <istream>
#include <numeric>
#include <ostream>
#include <random>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/seed_mix.h"

namespace org::detect {
namespace {

constexpr uint8_t kLeaf = 255;

struct TreeBuilder {
  const RegressionData& data;
  int mtry;
  int min_node_size;
  int max_depth;
  std::mt19937_64 rng;
  RegressionForest::Tree nodes;
  std::vector<double> importance;
  // Scratch.
  std::vector<std::pair<float, float>> pairs;
  std::vector<int> features;

  TreeBuilder(const RegressionData& d, int m, int min_size, int depth, uint64_t seed)
      : data(d), mtry(m), min_node_size(min_size), max_depth(depth), rng(seed),
        importance(d.num_features, 0.0), features(d.num_features) {
    std::iota(features.begin(), features.end(), 0);
  }

  struct Split {
    int feature = -1;
    float threshold = 0;
    double gain = 0;  // decrease of squared error
  };

  Split BestSplit(const std::vector<size_t>& idx, size_t begin, size_t end, double sum) {
    const size_t n = end - begin;
    Split best;
    // Partial Fisher-Yates: the first mtry entries are a random subset.
    for (int k = 0; k < mtry; ++k) {
      std::uniform_int_distribution<int> pick(k, data.num_features - 1);
      std::swap(features[k], features[pick(rng)]);
    }
    const double parent_term = sum * sum / static_cast<double>(n);
    for (int k = 0; k < mtry; ++k) {
      const int f = features[k];
      pairs.resize(n);
      for (size_t i = 0; i < n; ++i) {
        const size_t s = idx[begin + i];
        pairs[i] = {data.x[s * data.num_features + f], data.y[s]};
      }
      std::sort(pairs.begin(), pairs.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      if (pairs.front().first == pairs.back().first) continue;
      double left_sum = 0;
      for (size_t i = 0; i + 1 < n; ++i) {
        left_sum += pairs[i].second;
        if (pairs[i].first == pairs[i + 1].first) continue;
        const double nl = static_cast<double>(i + 1), nr = static_cast<double>(n - i - 1);
        const double right_sum = sum - left_sum;
        const double gain = left_sum * left_sum / nl + right_sum * right_sum / nr - parent_term;
        if (gain > best.gain + 1e-12) {
          best.gain = gain;
          best.feature = f;
          best.threshold = 0.5f * (pairs[i].first + pairs[i + 1].first);
          // Midpoint rounding may equal the upper value for adjacent floats.
          if (!(best.threshold < pairs[i + 1].first)) best.threshold = pairs[i].first;
        }
      }
    }
    return best;
  }

  // Builds the subtree of idx[begin, end) at nodes.size(); preorder.
  void Build(std::vector<size_t>& idx, size_t begin, size_t end, int depth) {
    const size_t n = end - begin;
    double sum = 0, sum_sq = 0;
    for (size_t i = begin; i < end; ++i) {
      const double y = data.y[idx[i]];
      sum += y;
      sum_sq += y * y;
    }
    const double mean = sum / static_cast<double>(n);
    const size_t self = nodes.size();
    nodes.push_back({static_cast<float>(mean), -1, kLeaf});
    const bool constant = sum_sq - sum * mean <= 1e-12 * std::max(1.0, sum_sq);
    if (n <= static_cast<size_t>(min_node_size) || constant || (max_depth > 0 && depth >= max_depth)) return;
    const Split split = BestSplit(idx, begin, end, sum);
    if (split.feature < 0) return;
    const auto mid_it = std::partition(idx.begin() + begin, idx.begin() + end, [&](size_t s) {
      return data.x[s * data.num_features + split.feature] <= split.threshold;
    });
    const size_t mid = static_cast<size_t>(mid_it - idx.begin());
    if (mid == begin || mid == end) return;  // cannot happen with a valid threshold
    importance[split.feature] += split.gain;
    nodes[self].feature = static_cast<uint8_t>(split.feature);
    nodes[self].value = split.threshold;
    Build(idx, begin, mid, depth + 1);
    nodes[self].right = static_cast<int32_t>(nodes.size());
    Build(idx, mid, end, depth + 1);
  }
};

float PredictTree(const RegressionForest::Tree& tree, const float* x) {
  size_t i = 0;
  while (tree[i].feature != kLeaf) {
    i = x[tree[i].feature] <= tree[i].value ? i + 1 : static_cast<size_t>(tree[i].right);
  }
  return tree[i].value;
}

template <typename T>
void WritePod(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
T ReadPod(std::istream& in, const std::string& source, const char* what) {
  T v{};
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw FormatError(source, 0, std::string("truncated forest data while reading ") + what);
  return v;
}

}  // namespace

bool ForestOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (num_trees < 1) return fail("forest.num_trees must be >= 1");
  if (mtry < 0) return fail("forest.mtry must be >= 0 (0 = floor(D/3))");
  if (min_node_size < 1) return fail("forest.min_node_size must be >= 1");
  if (max_depth < 0) return fail("forest.max_depth must be >= 0 (0 = unlimited)");
  return true;
}

void RegressionData::Add(const float* row, float target) {
  x.insert(x.end(), row, row + num_features);
  y.push_back(target);
}

RegressionForest RegressionForest::Train(const RegressionData& data, const ForestOptions& options,
                                         ForestSummary* summary) {
  std::string why;
  if (!options.Check(&why)) throw UsageError(why);
  ORG_CHECK(data.num_features > 0 && data.num_features < 255) << "features: " << data.num_features;
  ORG_CHECK(data.num_samples() > 0) << "no training samples";
  ORG_CHECK_EQ(data.x.size(), data.num_samples() * static_cast<size_t>(data.num_features));
  const auto start = std::chrono::steady_clock::now();
  const size_t n = data.num_samples();
  const int mtry = options.mtry > 0 ? std::min(options.mtry, data.num_features)
                                    : std::max(1, data.num_features / 3);

  RegressionForest forest;
  forest.num_features_ = data.num_features;
  forest.trees_.resize(options.num_trees);
  std::vector<std::vector<double>> importances(options.num_trees);
  std::vector<std::vector<std::pair<uint32_t, float>>> oob(options.num_trees);

  tbb::parallel_for(0, options.num_trees, [&](int t) {
    TreeBuilder builder(data, mtry, options.min_node_size, options.max_depth,
                        MixSeed(options.seed * 1000003ULL + static_cast<uint64_t>(t)));
    std::vector<size_t> idx(n);
    std::vector<uint8_t> in_bag(n, 0);
    std::uniform_int_distribution<size_t> draw(0, n - 1);
    for (size_t i = 0; i < n; ++i) {
      idx[i] = draw(builder.rng);
      in_bag[idx[i]] = 1;
    }
    builder.Build(idx, 0, n, 0);
    for (size_t i = 0; i < n; ++i) {
      if (!in_bag[i]) oob[t].push_back({static_cast<uint32_t>(i), PredictTree(builder.nodes, data.Row(i))});
    }
    forest.trees_[t] = std::move(builder.nodes);
    importances[t] = std::move(builder.importance);
  });

  if (summary) {
    *summary = ForestSummary{};
    summary->num_samples = n;
    std::vector<double> sum(n, 0.0);
    std::vector<int> count(n, 0);
    for (const auto& tree_oob : oob) {
      for (const auto& [i, p] : tree_oob) {
        sum[i] += p;
        ++count[i];
      }
    }
    double se = 0, y_mean = 0;
    for (size_t i = 0; i < n; ++i) y_mean += data.y[i];
    y_mean /= static_cast<double>(n);
    double var = 0;
    for (size_t i = 0; i < n; ++i) {
      var += (data.y[i] - y_mean) * (data.y[i] - y_mean);
      if (count[i] == 0) continue;
      const double d = sum[i] / count[i] - data.y[i];
      se += d * d;
      ++summary->oob_samples;
    }
    var /= static_cast<double>(n);
    summary->oob_mse = summary->oob_samples ? se / static_cast<double>(summary->oob_samples) : 0.0;
    summary->oob_variance_explained = var > 0 ? 1.0 - summary->oob_mse / var : 0.0;
    summary->importance.assign(data.num_features, 0.0);
    double total = 0;
    for (const auto& imp : importances) {
      for (int f = 0; f < data.num_features; ++f) summary->importance[f] += imp[f];
    }
    for (double v : summary->importance) total += v;
    if (total > 0) {
      for (double& v : summary->importance) v /= total;
    }
    summary->total_nodes = forest.num_nodes();
    summary->train_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return forest;
}

float RegressionForest::Predict(const float* features) const {
  ORG_CHECK(!trees_.empty()) << "predicting with an empty forest";
  double sum = 0;
  for (const Tree& tree : trees_) sum += PredictTree(tree, features);
  return static_cast<float>(sum / static_cast<double>(trees_.size()));
}

void RegressionForest::PredictBatch(const float* features, size_t stride, size_t n, float* out) const {
  ORG_CHECK(!trees_.empty()) << "predicting with an empty forest";
  double sum[kBatchBlock];
  for (size_t begin = 0; begin < n; begin += kBatchBlock) {
    const size_t count = std::min(kBatchBlock, n - begin);
    std::fill(sum, sum + count, 0.0);
    for (const Tree& tree : trees_) {
      for (size_t i = 0; i < count; ++i) sum[i] += PredictTree(tree, features + (begin + i) * stride);
    }
    for (size_t i = 0; i < count; ++i) out[begin + i] = static_cast<float>(sum[i] / static_cast<double>(trees_.size()));
  }
}

size_t RegressionForest::num_nodes() const {
  size_t total = 0;
  for (const Tree& t : trees_) total += t.size();
  return total;
}

void RegressionForest::Write(std::ostream& out) const {
  WritePod<uint32_t>(out, static_cast<uint32_t>(num_features_));
  WritePod<uint32_t>(out, static_cast<uint32_t>(trees_.size()));
  for (const Tree& tree : trees_) {
    WritePod<uint32_t>(out, static_cast<uint32_t>(tree.size()));
    for (const Node& node : tree) {
      WritePod<uint8_t>(out, node.feature);
      WritePod<float>(out, node.value);
    }
  }
}

RegressionForest RegressionForest::Read(std::istream& in, const std::string& source) {
  RegressionForest forest;
  const uint32_t num_features = ReadPod<uint32_t>(in, source, "the feature count");
  const uint32_t num_trees = ReadPod<uint32_t>(in, source, "the tree count");
  if (num_features == 0 || num_features >= 255) {
    throw FormatError(source, 0, "forest feature count " + std::to_string(num_features) + " not in 1..254");
  }
  if (num_trees == 0 || num_trees > 100000) {
    throw FormatError(source, 0, "forest tree count " + std::to_string(num_trees) + " not in 1..100000");
  }
  forest.num_features_ = static_cast<int>(num_features);
  forest.trees_.resize(num_trees);
  for (uint32_t t = 0; t < num_trees; ++t) {
    const uint32_t size = ReadPod<uint32_t>(in, source, "a tree size");
    if (size == 0 || size > (1u << 26)) throw FormatError(source, 0, "bad node count in tree " + std::to_string(t));
    Tree& tree = forest.trees_[t];
    tree.resize(size);
    for (Node& node : tree) {
      node.feature = ReadPod<uint8_t>(in, source, "a node");
      node.value = ReadPod<float>(in, source, "a node");
      if (node.feature != kLeaf && node.feature >= num_features) {
        throw FormatError(source, 0, "tree " + std::to_string(t) + " splits on feature " +
                                         std::to_string(node.feature) + " of " + std::to_string(num_features));
      }
    }
    // Rebuild the right-child links from the preorder: a stack of split nodes
    // waiting for their right subtree.
    std::vector<uint32_t> pending;
    for (uint32_t i = 0; i < size; ++i) {
      if (tree[i].feature == kLeaf) {
        if (i + 1 < size) {
          if (pending.empty()) throw FormatError(source, 0, "tree " + std::to_string(t) + " has nodes after its end");
          tree[pending.back()].right = static_cast<int32_t>(i + 1);
          pending.pop_back();
        }
      } else {
        pending.push_back(i);
      }
    }
    if (!pending.empty()) throw FormatError(source, 0, "tree " + std::to_string(t) + " is incomplete");
  }
  return forest;
}

}  // namespace org::detect
