// voxmatch train DATASET --out MODEL_DIR: self-supervised training on a dataset's crops.

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/progress.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/dataset.hpp"
#include "voxmatch/ssl/train.hpp"

namespace voxmatch::cli {
namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  fs::path dataset;
  fs::path out;
  std::optional<fs::path> crops;
  std::string loss = "simsiam";
  std::string positives = "none";
  std::optional<std::string> predictor_lr;
  ssl::TrainOptions options;
  bool force = false;
};

int runTrain(TrainArgs args) {
  const auto loss = ssl::parseLoss(args.loss);
  if (!loss) throw OptionError("--loss", "must be simclr, simsiam or triplet", args.loss);
  args.options.loss = *loss;
  if (args.predictor_lr) {
    if (*args.predictor_lr != "fixed" && *args.predictor_lr != "cosine") {
      throw OptionError("--predictor-lr", "must be fixed or cosine", *args.predictor_lr);
    }
    if (*loss != ssl::Loss::kSimSiam) {
      throw OptionError("--predictor-lr", "only simsiam has a predictor", args.loss);
    }
    args.options.fixed_predictor_rate = *args.predictor_lr == "fixed";
  }
  args.options.validate();
  io::requireOutputApart(
      "--out", args.out,
      {{"the dataset", args.dataset},
       {"the crop root", args.crops.value_or("")},
       {"the --positives file", args.positives == "none" || args.positives == "truth"
                                    ? fs::path()
                                    : fs::path(args.positives)}});
  const io::Dataset dataset = io::loadDataset(args.dataset, {}, io::Objects::kRead);
  const ssl::CropSet crops = ssl::loadCropSet(dataset, args.crops.value_or(args.dataset),
                                              args.options.image_size, args.options.split);
  ssl::PositiveLists positives;
  if (args.positives == "truth") {
    positives = ssl::truthPositives(crops);
  } else if (args.positives != "none") {
    positives = ssl::readPositives(args.positives, dataset, crops);
  }
  std::size_t with_positive = 0;
  const auto train_rows = crops.indices(true);
  for (const std::int64_t i : train_rows) {
    with_positive += !positives.empty() && !positives[static_cast<std::size_t>(i)].empty();
  }
  io::StagedFolder staged(args.out, args.force);
  ssl::SslNet net = ssl::makeNet(args.options);
  // The steps per epoch are known from the first report on.
  std::optional<ProgressBar> progress;
  const auto log = ssl::train(
      net, crops, positives, args.options,
      [&](int epoch, int step, int steps, double running, double rate) {
        if (!progress) {
          progress.emplace(
              "training",
              static_cast<std::size_t>(args.options.epochs) * static_cast<std::size_t>(steps),
              "step");
        }
        char status[96];
        std::snprintf(status, sizeof(status), "epoch %d/%d, loss %.4f, %.0f images/s", epoch,
                      args.options.epochs, running, rate);
        progress->update(static_cast<std::size_t>(epoch - 1) * static_cast<std::size_t>(steps) +
                             static_cast<std::size_t>(step),
                         status);
      });
  if (progress) progress->finish();
  ssl::writeModel(staged.path(), net, {args.options, args.positives, crops.classes, log});
  staged.commit();
  double rate = 0.0;
  for (const auto& e : log) rate += e.images_per_s / static_cast<double>(log.size());
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "trained " << args.loss << " (ResNet-18 x" << args.options.width << ", "
      << args.options.image_size << " px) on " << train_rows.size() << " crops of "
      << (crops.episodes.size() - crops.test_sessions) << " sessions (" << crops.test_sessions
      << " held out) for " << args.options.epochs << " epochs, positives " << args.positives << " ("
      << with_positive << " crops with one): loss " << log.front().loss << " -> "
      << log.back().loss;
  out.precision(0);
  out << ", " << rate << " images/s\nwrote " << (args.out / "model.pt").string()
      << ", model.json, loss.csv, loss.png\n";
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerTrain(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* sub = app.add_subcommand(
      "train", "Self-supervised training on the crops of a dataset (libtorch; MODEL_DIR)");
  sub->add_option("dataset", args->dataset, "folder of session folders with crops")->required();
  sub->add_option("--out", args->out, "model folder to write")->required();
  sub->add_option("--crops", args->crops,
                  "crop root written by `voxmatch crops` (default: the dataset)")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--loss", args->loss, "simclr, simsiam or triplet")->capture_default_str();
  sub->add_option("--positives", args->positives,
                  "none (two augmentations of one crop), truth (ground-truth views) or a "
                  "mining run's positives.jsonl")
      ->capture_default_str();
  auto& o = args->options;
  sub->add_option("--positive-probability", o.positive_probability,
                  "chance of taking a positive as the second view when there is one")
      ->capture_default_str();
  sub->add_option("--width", o.width, "ResNet-18 width (1: standard)")->capture_default_str();
  sub->add_option("--image-size", o.image_size, "input side, px")->capture_default_str();
  sub->add_option("--epochs", o.epochs, "epochs")->capture_default_str();
  sub->add_option("--batch-size", o.batch_size, "batch size")->capture_default_str();
  sub->add_option("--lr", o.learning_rate, "SGD learning rate at batch 256 (scaled linearly)")
      ->capture_default_str();
  sub->add_option("--weight-decay", o.weight_decay, "weight decay")->capture_default_str();
  sub->add_option("--predictor-lr", args->predictor_lr,
                  "simsiam: the predictor's rate, fixed at the base rate or on the cosine "
                  "schedule [fixed]");
  sub->add_option("--temperature", o.temperature, "simclr: NT-Xent temperature")
      ->capture_default_str();
  sub->add_option("--margin", o.margin, "triplet: margin of the cosine distance")
      ->capture_default_str();
  sub->add_option("--test-fraction", o.split.test_fraction,
                  "share of the sessions (the last by name) held out for testing")
      ->capture_default_str();
  sub->add_option("--seed", o.seed, "random seed (weights, order, augmentations)")
      ->capture_default_str();
  sub->add_option("--threads", o.threads, "libtorch threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--force", args->force, "replace an existing model folder");
  sub->callback([args, &runner] { runner = [args] { return runTrain(*args); }; });
}

}  // namespace voxmatch::cli
