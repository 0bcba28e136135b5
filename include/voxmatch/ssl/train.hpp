#pragma once
// Self-supervised training on a dataset's crops (voxmatch train).
//
// Each step takes a batch of training items and two views of each: the first an augmented
// copy of the item's crop; the second an augmented copy of one of its positives, drawn
// anew every epoch with probability `positive_probability` when it has any, and of the item
// itself otherwise (positives none: always itself, SimCLR's "Standard").
// SGD with momentum, a cosine learning-rate schedule to zero (for SimSiam's predictor
// optionally none), weight decay.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "voxmatch/ssl/augment.hpp"
#include "voxmatch/ssl/data.hpp"
#include "voxmatch/ssl/model.hpp"

namespace voxmatch::ssl {

struct TrainOptions {
  Loss loss = Loss::kSimSiam;
  double width = 0.25;  ///< ResNet-18 width (1: standard)
  int image_size = 32;  ///< crops are resized to this (8–256)
  int epochs = 30;
  int batch_size = 128;
  double learning_rate = 0.05;  ///< at batch 256; scaled linearly with the batch size
  double momentum = 0.9;
  double weight_decay = 5e-4;
  double temperature = 0.5;  ///< simclr
  double margin = 0.3;       ///< triplet
  double positive_probability = 1.0;
  /// simsiam: the predictor keeps the base rate while the rest follows the cosine schedule
  /// (SimSiam's fixed predictor learning rate); no effect on the other losses, which have no
  /// predictor.
  bool fixed_predictor_rate = true;
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: every core
  AugmentOptions augment;
  SplitOptions split;

  /// Throws OptionError naming the field for any value out of range: epochs 1–10000, batch
  /// 2–4096, positive rates and the learning rate as probabilities and positive numbers.
  void validate() const;
};

/// A fresh network for `options` (loss, width), its weights drawn from libtorch's generator
/// seeded with options.seed: the same options give the same initial weights.
[[nodiscard]] SslNet makeNet(const TrainOptions& options);

/// The item whose crop gives item `item`'s second view in epoch `epoch`: with probability
/// `positive_probability`, one of its positives drawn uniformly, when it has any; the item
/// itself otherwise. Deterministic in (seed, epoch, item).
[[nodiscard]] std::int64_t drawPartner(const PositiveLists& positives, std::int64_t item,
                                       double positive_probability, std::uint64_t seed, int epoch);

/// One epoch's figures.
struct EpochLog {
  int epoch = 0;
  double loss = 0.0;
  double images_per_s = 0.0;
};

/// What a trained model directory holds besides the weights.
struct ModelInfo {
  TrainOptions options;
  std::string positives;  ///< none, truth or the positives file
  std::vector<std::string> classes;
  std::vector<EpochLog> log;
};

/// Trains on the training items of `crops` with `positives` (one list per item; empty lists
/// for positives none). Deterministic: the same data, options and thread count give the same
/// losses. `progress` (may be empty) gets (epoch, step, steps per epoch, running loss, images/s).
[[nodiscard]] std::vector<EpochLog> train(
    SslNet& net, const CropSet& crops, const PositiveLists& positives, const TrainOptions& options,
    const std::function<void(int, int, int, double, double)>& progress = {});

/// Writes MODEL_DIR's contents into an existing folder: model.pt (libtorch archive of the
/// network), model.json (options, positives, classes, the loss per epoch), loss.csv and
/// loss.png.
void writeModel(const std::filesystem::path& folder, SslNet& net, const ModelInfo& info);

/// Reads a model folder back. Throws DataError naming model.json (missing, malformed, a
/// field out of range) or model.pt (missing, or not of the architecture model.json names).
[[nodiscard]] std::pair<SslNet, ModelInfo> readModel(const std::filesystem::path& folder);

/// The threads libtorch uses for `threads` (0: every core).
void setThreads(int threads);

}  // namespace voxmatch::ssl
