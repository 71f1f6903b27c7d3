#include "detect/regression_forest.h"

#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "core/error.h"

namespace org::detect {
namespace {

// y = [x0 > 0.5] with two distractor features.
RegressionData StepData(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  RegressionData d;
  d.num_features = 3;
  for (int i = 0; i < n; ++i) {
    const float row[3] = {u(rng), u(rng), u(rng)};
    d.Add(row, row[0] > 0.5f ? 1.f : 0.f);
  }
  return d;
}

TEST(RegressionForest, FitsAStepWithLowOobError) {
  ForestSummary summary;
  ForestOptions options;
  const RegressionForest forest = RegressionForest::Train(StepData(600, 1), options, &summary);
  EXPECT_EQ(forest.num_trees(), 50);
  EXPECT_LT(summary.oob_mse, 0.02);
  EXPECT_GT(summary.oob_variance_explained, 0.9);
  EXPECT_GT(summary.oob_samples, 590u);
  ASSERT_EQ(summary.importance.size(), 3u);
  EXPECT_GT(summary.importance[0], 0.8);
  const float low[3] = {0.2f, 0.9f, 0.1f}, high[3] = {0.8f, 0.1f, 0.9f};
  EXPECT_LT(forest.Predict(low), 0.1f);
  EXPECT_GT(forest.Predict(high), 0.9f);
}

TEST(RegressionForest, ReproducibleFromSeed) {
  ForestOptions options;
  options.num_trees = 8;
  const RegressionData d = StepData(200, 2);
  const RegressionForest a = RegressionForest::Train(d, options), b = RegressionForest::Train(d, options);
  options.seed = 2;
  const RegressionForest c = RegressionForest::Train(d, options);
  EXPECT_EQ(a.num_nodes(), b.num_nodes());
  const float x[3] = {0.51f, 0.3f, 0.3f};
  EXPECT_EQ(a.Predict(x), b.Predict(x));
  // Another seed grows other trees.
  bool differs = a.num_nodes() != c.num_nodes();
  for (int i = 0; i < 100 && !differs; ++i) {
    const float y[3] = {0.01f * i, 0.3f, 0.7f};
    differs = a.Predict(y) != c.Predict(y);
  }
  EXPECT_TRUE(differs);
}

// Trees are grown in parallel, each from its own seeded stream: one thread
// and four threads grow the same forest, node for node, with the same OOB error.
TEST(RegressionForest, IdenticalForAnyNumberOfThreads) {
  ForestOptions options;
  options.num_trees = 12;
  const RegressionData d = StepData(300, 3);
  RegressionForest one, four;
  ForestSummary one_summary, four_summary;
  tbb::task_arena(1).execute([&] { one = RegressionForest::Train(d, options, &one_summary); });
  tbb::task_arena(4).execute([&] { four = RegressionForest::Train(d, options, &four_summary); });
  ASSERT_EQ(one.num_trees(), four.num_trees());
  for (int t = 0; t < one.num_trees(); ++t) {
    const auto& a = one.trees()[t];
    const auto& b = four.trees()[t];
    ASSERT_EQ(a.size(), b.size()) << "tree " << t;
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].feature, b[i].feature);
      EXPECT_EQ(a[i].value, b[i].value);
      EXPECT_EQ(a[i].right, b[i].right);
    }
  }
  EXPECT_EQ(one_summary.oob_mse, four_summary.oob_mse);
}

// The batch gives Predict()'s values to the bit, for a batch that is no
// multiple of its block, rows wider than the forest's features, and none.
TEST(RegressionForest, PredictBatchEqualsPredictToTheBit) {
  ForestOptions options;
  options.num_trees = 20;
  const RegressionForest forest = RegressionForest::Train(StepData(500, 4), options);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  constexpr size_t kStride = 5, kCount = 700;  // 3 features read of 5
  std::vector<float> rows(kCount * kStride);
  for (float& v : rows) v = u(rng);
  std::vector<float> batch(kCount, -1.f);
  forest.PredictBatch(rows.data(), kStride, kCount, batch.data());
  int low = 0, high = 0;
  for (size_t i = 0; i < kCount; ++i) {
    ASSERT_EQ(batch[i], forest.Predict(rows.data() + i * kStride)) << "row " << i;
    low += batch[i] < 0.1f;
    high += batch[i] > 0.9f;
  }
  // The step is found on both sides (about half the rows each), not a constant.
  EXPECT_GT(low, 250);
  EXPECT_GT(high, 250);
  forest.PredictBatch(rows.data(), kStride, 0, batch.data());  // no rows: nothing read or written
}

TEST(RegressionForest, LeavesRespectMinNodeSize) {
  ForestOptions options;
  options.num_trees = 1;
  options.min_node_size = 1000;  // more than the samples: a single leaf
  const RegressionForest f = RegressionForest::Train(StepData(100, 3), options);
  EXPECT_EQ(f.num_nodes(), 1u);
}

TEST(RegressionForest, WriteReadRoundTripGivesIdenticalPredictions) {
  ForestOptions options;
  options.num_trees = 10;
  const RegressionForest forest = RegressionForest::Train(StepData(300, 4), options);
  std::stringstream buffer;
  forest.Write(buffer);
  const RegressionForest back = RegressionForest::Read(buffer, "mem");
  EXPECT_EQ(back.num_nodes(), forest.num_nodes());
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 200; ++i) {
    const float x[3] = {u(rng), u(rng), u(rng)};
    EXPECT_EQ(back.Predict(x), forest.Predict(x));
  }
}

TEST(RegressionForest, ReadRejectsTruncatedData) {
  ForestOptions options;
  options.num_trees = 2;
  const RegressionForest forest = RegressionForest::Train(StepData(50, 5), options);
  std::stringstream buffer;
  forest.Write(buffer);
  std::string bytes = buffer.str();
  bytes.resize(bytes.size() - 3);
  std::stringstream truncated(bytes);
  EXPECT_THROW(RegressionForest::Read(truncated, "cut.bin"), FormatError);
}

}  // namespace
}  // namespace org::detect
