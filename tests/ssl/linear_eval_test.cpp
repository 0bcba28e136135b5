#include "voxmatch/ssl/linear_eval.hpp"

#include <cmath>
#include <map>

#include "test_util.hpp"

namespace voxmatch::ssl {
namespace {

TEST(LinearEval, SeparableFeaturesAreClassifiedPerfectlyShuffledLabelsAtChance) {
  torch::manual_seed(4);
  const int n = 240, classes = 4;
  std::vector<int> labels(n);
  torch::Tensor features = torch::randn({n, 8}) * 0.1;
  for (int i = 0; i < n; ++i) {
    labels[static_cast<std::size_t>(i)] = i % classes;
    features[i][i % classes] += 1.0;
  }
  std::vector<std::int64_t> train, test;
  for (int i = 0; i < n; ++i) (i < 160 ? train : test).push_back(i);
  const torch::Tensor x = normaliseFeatures(features, train);
  const LinearClassifier c = fitLogistic(x, labels, train, classes, {}, 1);
  const torch::Tensor test_x = x.index_select(0, torch::tensor(test));
  const Accuracy a = accuracy(c.predict(test_x), labels, test);
  EXPECT_DOUBLE_EQ(a.top1, 1.0);
  EXPECT_DOUBLE_EQ(a.balanced_top1, 1.0);
  EXPECT_EQ(a.count, test.size());
  // Labels unrelated to the features: about a quarter right.
  std::vector<int> shuffled(n);
  torch::manual_seed(5);
  const torch::Tensor permutation = torch::randperm(n);
  for (int i = 0; i < n; ++i)
    shuffled[static_cast<std::size_t>(i)] =
        labels[static_cast<std::size_t>(permutation[i].item<std::int64_t>())];
  const LinearClassifier s = fitLogistic(x, shuffled, train, classes, {}, 1);
  EXPECT_LT(accuracy(s.predict(test_x), shuffled, test).top1, 0.45);
}

TEST(LinearEval, EffectiveRankByHand) {
  // ±e0 … ±e3 in 6 columns: four equal singular values, rank 4.
  torch::Tensor spread = torch::zeros({9, 6});
  for (int k = 0; k < 4; ++k) {
    spread[2 * k][k] = 1.0;
    spread[2 * k + 1][k] = -1.0;
  }
  spread[8] = torch::full({6}, 50.0);  // not among the rows
  const std::vector<std::int64_t> rows = {0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_NEAR(effectiveRank(spread, rows), 4.0, 1e-9);
  // Collinear rows, offset from the origin: rank 1.
  torch::Tensor line = torch::zeros({5, 3});
  for (int t = 0; t < 5; ++t) line[t] = torch::tensor({1.0 + t, 2.0 * t, -3.0 * t});
  EXPECT_NEAR(effectiveRank(line, {0, 1, 2, 3, 4}), 1.0, 1e-6);
  // (±2, 0) and (0, ±1): singular values 2√2 and √2, p = 2/3 and 1/3.
  const torch::Tensor two = torch::tensor({2.0, 0.0, -2.0, 0.0, 0.0, 1.0, 0.0, -1.0}).view({4, 2});
  const double expected = std::exp(-(2.0 / 3.0 * std::log(2.0 / 3.0) + std::log(1.0 / 3.0) / 3.0));
  EXPECT_NEAR(effectiveRank(two, {0, 1, 2, 3}), expected, 1e-9);
  EXPECT_THROW((void)effectiveRank(two, {1}), std::invalid_argument);
}

TEST(LinearEval, SubsetsArePerClassAndRoundedUp) {
  // Class 0: 50 candidates, class 1: 7, class 2: 1; a false positive (−1) is never chosen.
  std::vector<int> labels;
  std::vector<std::int64_t> candidates;
  for (int i = 0; i < 50; ++i) labels.push_back(0);
  for (int i = 0; i < 7; ++i) labels.push_back(1);
  labels.push_back(2);
  labels.push_back(-1);
  for (std::size_t i = 0; i < labels.size(); ++i)
    candidates.push_back(static_cast<std::int64_t>(i));
  const auto count = [&](const std::vector<std::int64_t>& subset) {
    std::map<int, int> c;
    for (const std::int64_t i : subset) ++c[labels[static_cast<std::size_t>(i)]];
    return c;
  };
  auto c = count(labelSubset(candidates, labels, 0.1, 3));
  EXPECT_EQ(c[0], 5);
  EXPECT_EQ(c[1], 1);  // ⌈0.7⌉
  EXPECT_EQ(c[2], 1);
  EXPECT_EQ(c.count(-1), 0u);
  c = count(labelSubset(candidates, labels, 0.01, 3));
  EXPECT_EQ(c[0], 1);
  c = count(labelSubset(candidates, labels, 1.0, 3));
  EXPECT_EQ(c[0], 50);
  EXPECT_EQ(labelSubset(candidates, labels, 0.1, 3), labelSubset(candidates, labels, 0.1, 3));
  EXPECT_NE(labelSubset(candidates, labels, 0.1, 3), labelSubset(candidates, labels, 0.1, 4));
  EXPECT_THROW((void)labelSubset(candidates, labels, 0.0, 3), OptionError);
  EXPECT_THROW((void)labelSubset(candidates, labels, 1.5, 3), OptionError);
}

TEST(LinearEval, BalancedTopOneIsTheMeanOfPerClassRecalls) {
  // Class 0: 3 of 4 right; class 1: 0 of 1 right.
  const std::vector<int> truth = {0, 0, 0, 0, 1};
  const torch::Tensor predicted = torch::tensor({0, 0, 0, 1, 0}, torch::kLong);
  const Accuracy a = accuracy(predicted, truth, {0, 1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(a.top1, 0.6);
  EXPECT_DOUBLE_EQ(a.balanced_top1, 0.375);
}

}  // namespace
}  // namespace voxmatch::ssl
