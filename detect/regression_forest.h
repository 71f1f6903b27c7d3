#pragma once

// Random forest regression (Breiman 2001), as R's randomForest does it:
// every tree is grown on a bootstrap sample of the training set; at every
// node mtry = floor(D / 3) features are drawn at random and the split
// (feature, threshold) minimising the summed squared error of the two
// children is taken; nodes with at most `min_node_size` samples (or constant
// targets) become leaves holding the mean target; trees are not pruned and
// have no depth limit. A prediction is the mean of the trees' leaf values.
//
// Out-of-bag (OOB) error: every sample is predicted by the trees whose
// bootstrap left it out; the mean squared error of those predictions (and
// the share of the target variance it explains) estimates the test error.
// Feature importance: the total decrease of squared error of the splits on
// each feature, summed over all trees (R's IncNodePurity), normalised to sum 1.
//
// Trees are trained in parallel (TBB); each tree draws from its own random
// stream seeded by (seed, tree index), so a forest is reproducible from its
// seed whatever the number of threads.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace org::detect {

struct ForestOptions {
  int num_trees = 50;      // R: ntree (the paper: 50)
  int mtry = 0;            // features tried per node; 0 = floor(D / 3), at least 1
  int min_node_size = 5;   // R: nodesize for regression; nodes <= this are leaves
  int max_depth = 0;       // 0 = unlimited (R)
  uint64_t seed = 1;       // reproducibility
  bool Check(std::string* why) const;
};

// A training set: row-major samples x features, one target per sample.
struct RegressionData {
  int num_features = 0;
  std::vector<float> x;  // size = num_samples * num_features
  std::vector<float> y;
  size_t num_samples() const { return y.size(); }
  const float* Row(size_t i) const { return x.data() + i * num_features; }
  void Add(const float* row, float target);
};

struct ForestSummary {
  size_t num_samples = 0;
  double oob_mse = 0;                 // over samples with at least one OOB tree
  double oob_variance_explained = 0;  // 1 - oob_mse / var(y), R's "% Var explained" / 100
  size_t oob_samples = 0;
  std::vector<double> importance;     // per feature, sums to 1 (or all 0)
  size_t total_nodes = 0;
  double train_seconds = 0;
};

class RegressionForest {
 public:
  RegressionForest() = default;

  // Trains on `data` (at least 1 sample). Throws org::Error on bad options.
  static RegressionForest Train(const RegressionData& data, const ForestOptions& options,
                                ForestSummary* summary = nullptr);

  // Mean of the trees' predictions for one sample of num_features() values.
  float Predict(const float* features) const;
  // Predict() of `n` samples, row i at features + i * stride, into out[i]:
  // the same values to the bit (each sample sums its trees in the same
  // order), computed tree by tree over the batch, so that a tree's nodes
  // (~100 KB for 20 000 samples) stay in cache while the batch walks it
  // instead of every sample fetching all the trees' nodes (several MB).
  // Samples that walk a tree together in PredictBatch (callers filling
  // blocks of rows for it take the same size).
  static constexpr size_t kBatchBlock = 256;
  void PredictBatch(const float* features, size_t stride, size_t n, float* out) const;
  bool empty() const { return trees_.empty(); }
  int num_features() const { return num_features_; }
  int num_trees() const { return static_cast<int>(trees_.size()); }
  size_t num_nodes() const;

  // Compact binary form: per tree its node count, then the nodes in preorder,
  // each one byte (split feature, or 255 for a leaf) and one float32
  // (threshold, or leaf value); the tree shape follows from the preorder.
  // Read() throws org::FormatError naming `source` on truncated or bad data.
  void Write(std::ostream& out) const;
  static RegressionForest Read(std::istream& in, const std::string& source);

  // Nodes in preorder; a split sends x[feature] <= threshold left.
  struct Node {
    float value = 0;       // threshold (split) or prediction (leaf)
    int32_t right = -1;    // index of the right child; left child = this + 1; -1 = leaf
    uint8_t feature = 255; // 255 = leaf
  };
  using Tree = std::vector<Node>;
  const std::vector<Tree>& trees() const { return trees_; }

 private:
  int num_features_ = 0;
  std::vector<Tree> trees_;
};

}  // namespace org::detect
