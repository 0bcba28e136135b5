// voxmatch linear-eval MODEL_DIR DATASET: the learnt representation under linear evaluation.

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/dataset.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/ssl/linear_eval.hpp"
#include "voxmatch/ssl/train.hpp"

namespace voxmatch::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct LinearEvalArgs {
  fs::path model;
  fs::path dataset;
  std::optional<fs::path> crops;
  std::vector<double> labels = {1, 10, 100};
  bool supervised = false;
  int supervised_epochs = 30;
  std::optional<fs::path> embeddings;
  bool json = false;
  std::uint64_t seed = 1;
  int threads = 0;
};

// A float32 .npy file (format 1.0) of a [rows, cols] tensor, row-major.
std::string npyBytes(const torch::Tensor& matrix) {
  const torch::Tensor m = matrix.to(torch::kFloat32).contiguous();
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(m.size(0)) + ", " + std::to_string(m.size(1)) + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(1);
  out += static_cast<char>(0);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  out.append(reinterpret_cast<const char*>(m.data_ptr<float>()),
             static_cast<std::size_t>(m.numel()) * sizeof(float));
  return out;
}

int runLinearEval(const LinearEvalArgs& args) {
  if (args.embeddings) {
    io::requireOutputApart("--embeddings", *args.embeddings,
                           {{"the model", args.model},
                            {"the dataset", args.dataset},
                            {"the crop root", args.crops.value_or("")}});
  }
  if (args.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(args.threads));
  }
  if (args.labels.empty()) throw OptionError("--labels", "needs at least one percentage");
  for (const double l : args.labels) {
    if (!std::isfinite(l) || l <= 0.0 || l > 100.0) {
      throw OptionError("--labels", "each percentage must be in (0, 100]", io::formatDouble(l));
    }
  }
  if (args.supervised_epochs < 1 || args.supervised_epochs > 10000) {
    throw OptionError("--supervised-epochs", "must be 1-10000",
                      std::to_string(args.supervised_epochs));
  }
  ssl::setThreads(args.threads);
  auto [net, info] = ssl::readModel(args.model);
  const io::Dataset dataset = io::loadDataset(args.dataset, {}, io::Objects::kRead);
  const ssl::CropSet crops = ssl::loadCropSet(dataset, args.crops.value_or(args.dataset),
                                              info.options.image_size, info.options.split);
  std::vector<int> labels;
  for (const auto& item : crops.items) labels.push_back(item.label);
  std::vector<std::int64_t> train_rows, test_rows;
  for (std::size_t i = 0; i < crops.items.size(); ++i) {
    if (labels[i] < 0) continue;
    (crops.items[i].train ? train_rows : test_rows).push_back(static_cast<std::int64_t>(i));
  }
  if (train_rows.empty() || test_rows.empty()) {
    throw DataError(args.dataset, 0, "linear evaluation needs labelled crops in both splits");
  }
  const torch::Tensor raw_features = ssl::extractFeatures(net->backbone, crops.images);
  const double feature_rank = ssl::effectiveRank(raw_features, train_rows);
  const torch::Tensor features = ssl::normaliseFeatures(raw_features, train_rows);
  const int classes = static_cast<int>(crops.classes.size());
  json rows = json::array();
  std::ostringstream table;
  table << "| labels | training crops | method | Top-1 | balanced Top-1 "
           "|\n|---:|---:|---|---:|---:|\n";
  const auto add = [&](double percent, std::size_t n, const std::string& method,
                       const ssl::Accuracy& a) {
    rows.push_back({{"labels_percent", percent},
                    {"training_crops", n},
                    {"method", method},
                    {"top1", a.top1},
                    {"balanced_top1", a.balanced_top1},
                    {"test_crops", a.count}});
    char line[160];
    std::snprintf(line, sizeof(line), "| %g %% | %zu | %s | %.1f | %.1f |\n", percent, n,
                  method.c_str(), 100.0 * a.top1, 100.0 * a.balanced_top1);
    table << line;
  };
  const torch::Tensor test_features = features.index_select(0, torch::tensor(test_rows));
  for (const double percent : args.labels) {
    const auto subset = ssl::labelSubset(train_rows, labels, percent / 100.0, args.seed);
    const ssl::LinearClassifier classifier =
        ssl::fitLogistic(features, labels, subset, classes, {}, args.seed);
    add(percent, subset.size(), "linear",
        ssl::accuracy(classifier.predict(test_features), labels, test_rows));
    if (args.supervised) {
      ssl::SupervisedOptions s;
      s.width = info.options.width;
      s.epochs = args.supervised_epochs;
      s.batch_size = info.options.batch_size;
      s.seed = args.seed;
      add(percent, subset.size(), "supervised (random init)",
          ssl::accuracy(ssl::supervisedPredictions(crops, labels, subset, classes, test_rows, s),
                        labels, test_rows));
    }
  }
  if (args.embeddings) {
    io::writeFileAtomically(*args.embeddings, npyBytes(features));
    std::ostringstream index;
    index << "row,episode,detection,label,split\n";
    for (std::size_t i = 0; i < crops.items.size(); ++i) {
      const auto& item = crops.items[i];
      index << i << ',' << crops.episodes[item.episode] << ',' << item.detection.value() << ','
            << (item.label >= 0 ? crops.classes[static_cast<std::size_t>(item.label)] : "") << ','
            << (item.train ? "train" : "test") << '\n';
    }
    fs::path csv = *args.embeddings;
    csv.replace_extension(".csv");
    io::writeFileAtomically(csv, index.str());
  }
  if (args.json) {
    const json j = {{"model", args.model.string()},
                    {"loss", std::string(ssl::toString(info.options.loss))},
                    {"positives", info.positives},
                    {"classes", crops.classes},
                    {"training_crops", train_rows.size()},
                    {"test_crops", test_rows.size()},
                    {"feature_dim", features.size(1)},
                    {"feature_rank", feature_rank},
                    {"results", rows}};
    std::cout << j.dump(1) << "\n";
  } else {
    std::cout << "linear evaluation of " << args.model.string() << " ("
              << ssl::toString(info.options.loss) << ", positives " << info.positives << ") on "
              << test_rows.size() << " test crops of " << crops.test_sessions
              << " held-out sessions, " << classes << " classes; features of effective rank "
              << std::fixed << std::setprecision(1) << feature_rank << " of " << features.size(1)
              << ":\n"
              << table.str();
  }
  return kExitOk;
}

}  // namespace

void registerLinearEval(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<LinearEvalArgs>();
  CLI::App* sub = app.add_subcommand(
      "linear-eval", "Linear evaluation of a trained model on a dataset's held-out sessions");
  sub->add_option("model", args->model, "model folder written by `voxmatch train`")->required();
  sub->add_option("dataset", args->dataset, "the dataset it was trained on")->required();
  sub->add_option("--crops", args->crops, "crop root (default: the dataset)")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--labels", args->labels, "percentages of the training labels to fit on")
      ->delimiter(',');
  sub->add_flag("--supervised", args->supervised,
                "also the supervised baseline from random initialisation on the same labels");
  sub->add_option("--supervised-epochs", args->supervised_epochs, "its epochs")
      ->capture_default_str();
  sub->add_option("--embeddings", args->embeddings,
                  "write the normalised features as FILE.npy (float32) and FILE.csv (rows)");
  sub->add_flag("--json", args->json, "print JSON instead of the table");
  sub->add_option("--seed", args->seed, "label subsets and folds")->capture_default_str();
  sub->add_option("--threads", args->threads, "libtorch threads (0: every core)")
      ->capture_default_str();
  sub->callback([args, &runner] { runner = [args] { return runLinearEval(*args); }; });
}

}  // namespace voxmatch::cli
