#pragma once
// Linear evaluation of a frozen representation (voxmatch linear-eval): features of the
// backbone (before the projector) for every crop, standardised with the training items'
// mean and deviation and L2-normalised; a multinomial logistic regression trained on a label
// subset of the training items, its L2 penalty chosen by stratified cross-validation on that
// subset; Top-1 and balanced Top-1 (the mean of per-class recalls) on the test items.

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "voxmatch/ssl/augment.hpp"
#include "voxmatch/ssl/data.hpp"
#include "voxmatch/ssl/model.hpp"

namespace voxmatch::ssl {

/// Backbone features [N, D] of `images` (uint8 [N, 3, S, S]), in evaluation mode, batched.
[[nodiscard]] torch::Tensor extractFeatures(ResNet18& backbone, const torch::Tensor& images);

/// Standardise with the rows `fit_rows` (their mean and standard deviation per column) and
/// L2-normalise every row.
[[nodiscard]] torch::Tensor normaliseFeatures(const torch::Tensor& features,
                                              const std::vector<std::int64_t>& fit_rows);

/// The effective rank of the rows `rows` of `features` (RankMe, Garrido et al. 2023):
/// exp(−Σ p_k log p_k) with p_k the singular values of the centred rows over their sum —
/// between 1 (every row on one line: collapse) and min(rows, columns) (equal variance in
/// every direction). Throws std::invalid_argument for fewer than two rows.
[[nodiscard]] double effectiveRank(const torch::Tensor& features,
                                   const std::vector<std::int64_t>& rows);

/// A label subset: per class, ⌈fraction × its count⌉ of `candidates` (so every class keeps
/// at least one example and the classes keep their imbalance), drawn by `seed`; sorted.
/// Throws OptionError("labels") for a fraction outside (0, 1].
[[nodiscard]] std::vector<std::int64_t> labelSubset(const std::vector<std::int64_t>& candidates,
                                                    const std::vector<int>& labels, double fraction,
                                                    std::uint64_t seed);

struct LogisticOptions {
  std::vector<double> penalties = {1e-5, 1e-4, 1e-3, 1e-2, 1e-1};  ///< candidates for CV
  int folds = 3;
  int iterations = 100;  ///< L-BFGS iterations per fit
};

/// A multinomial logistic regression (weights [D, C], bias [C]).
struct LinearClassifier {
  torch::Tensor weight;
  torch::Tensor bias;
  double penalty = 0.0;  ///< the L2 penalty it was fitted with
  [[nodiscard]] torch::Tensor predict(const torch::Tensor& features) const;
};

/// Fits on rows `rows` of features with labels (0 … classes − 1), the penalty chosen by
/// stratified `folds`-fold cross-validation on those rows (the folds shrink to the smallest
/// class's count; with a class of one example the middle candidate is taken without CV).
[[nodiscard]] LinearClassifier fitLogistic(const torch::Tensor& features,
                                           const std::vector<int>& labels,
                                           const std::vector<std::int64_t>& rows, int classes,
                                           const LogisticOptions& options, std::uint64_t seed);

struct Accuracy {
  double top1 = 0.0;
  double balanced_top1 = 0.0;
  std::size_t count = 0;
};

/// Top-1 and balanced Top-1 of `predicted` against `truth` over `rows`.
[[nodiscard]] Accuracy accuracy(const torch::Tensor& predicted, const std::vector<int>& truth,
                                const std::vector<std::int64_t>& rows);

/// The supervised baseline: a ResNet-18 of `width` from random initialisation (seeded) and a
/// linear head, trained with cross-entropy on the augmented crops of `rows` (SGD, momentum
/// 0.9, cosine schedule, weight decay 5e-4), then its predictions for `test_rows`
/// (un-augmented).
struct SupervisedOptions {
  double width = 0.25;
  int epochs = 30;
  int batch_size = 128;
  double learning_rate = 0.05;  ///< at batch 256
  std::uint64_t seed = 1;
  AugmentOptions augment;
};
[[nodiscard]] torch::Tensor supervisedPredictions(
    const CropSet& crops, const std::vector<int>& labels, const std::vector<std::int64_t>& rows,
    int classes, const std::vector<std::int64_t>& test_rows, const SupervisedOptions& options);

}  // namespace voxmatch::ssl
