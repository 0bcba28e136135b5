#include "voxmatch/ssl/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>

#include "sgd_schedule.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/eval/plot.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/sim/random.hpp"
#include "voxmatch/ssl/losses.hpp"

namespace voxmatch::ssl {
namespace fs = std::filesystem;
using nlohmann::json;

void TrainOptions::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || !(v > 0.0)) {
      throw OptionError(name, "must be a positive number", io::formatDouble(v));
    }
  };
  if (epochs < 1 || epochs > 10000) {
    throw OptionError("epochs", "must be 1-10000", std::to_string(epochs));
  }
  if (batch_size < 2 || batch_size > 4096) {
    throw OptionError("batch_size", "must be 2-4096", std::to_string(batch_size));
  }
  if (image_size < 8 || image_size > 256) {
    throw OptionError("image_size", "must be 8-256 px", std::to_string(image_size));
  }
  positive(learning_rate, "learning_rate");
  positive(temperature, "temperature");
  positive(margin, "margin");
  if (!std::isfinite(momentum) || momentum < 0.0 || momentum >= 1.0) {
    throw OptionError("momentum", "must be in [0, 1)", io::formatDouble(momentum));
  }
  if (!std::isfinite(weight_decay) || weight_decay < 0.0) {
    throw OptionError("weight_decay", "must be >= 0", io::formatDouble(weight_decay));
  }
  if (!std::isfinite(positive_probability) || positive_probability < 0.0 ||
      positive_probability > 1.0) {
    throw OptionError("positive_probability", "must be in [0, 1]",
                      io::formatDouble(positive_probability));
  }
  if (threads < 0)
    throw OptionError("threads", "must be >= 0 (0: every core)", std::to_string(threads));
  (void)ResNet18(width);  // validates the width
  augment.validate();
  split.validate();
}

void setThreads(int threads) {
  const int n =
      threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(n);
}

SslNet makeNet(const TrainOptions& options) {
  torch::manual_seed(options.seed);
  return SslNet(options.loss, options.width);
}

std::int64_t drawPartner(const PositiveLists& positives, std::int64_t item,
                         double positive_probability, std::uint64_t seed, int epoch) {
  if (positives.empty()) return item;
  const auto& list = positives[static_cast<std::size_t>(item)];
  sim::Rng draw(viewSeed(seed, epoch, item, 2));
  if (list.empty() || !(draw.uniform() < positive_probability)) return item;
  return list[static_cast<std::size_t>(
      draw.integer(0, static_cast<std::int64_t>(list.size()) - 1))];
}

namespace {

// Two views of a batch: the item's and its partner's, each augmented by its own seed.
std::pair<torch::Tensor, torch::Tensor> views(const CropSet& crops, const PositiveLists& positives,
                                              const std::vector<std::int64_t>& batch,
                                              const TrainOptions& o, int epoch) {
  std::vector<torch::Tensor> first, second;
  for (const std::int64_t i : batch) {
    const std::int64_t partner = drawPartner(positives, i, o.positive_probability, o.seed, epoch);
    first.push_back(
        augment(toFloat(crops.images[i]), o.image_size, o.augment, viewSeed(o.seed, epoch, i, 0)));
    second.push_back(augment(toFloat(crops.images[partner]), o.image_size, o.augment,
                             viewSeed(o.seed, epoch, i, 1)));
  }
  return {torch::stack(first), torch::stack(second)};
}

torch::Tensor lossOf(SslNet& net, const torch::Tensor& x1, const torch::Tensor& x2,
                     const TrainOptions& o, sim::Rng& rng) {
  const torch::Tensor z1 = net->projector->forward(net->backbone->forward(x1));
  const torch::Tensor z2 = net->projector->forward(net->backbone->forward(x2));
  switch (o.loss) {
    case Loss::kSimClr:
      return ntXentLoss(z1, z2, o.temperature);
    case Loss::kSimSiam:
      return simSiamLoss(net->predictor->forward(z1), net->predictor->forward(z2), z1, z2);
    case Loss::kTriplet: {
      // A random other member of the batch as each anchor's negative.
      const std::int64_t n = z1.size(0);
      std::vector<std::int64_t> negative(static_cast<std::size_t>(n));
      for (std::int64_t k = 0; k < n; ++k) {
        const std::int64_t m = rng.integer(0, n - 2);
        negative[static_cast<std::size_t>(k)] = m >= k ? m + 1 : m;
      }
      return tripletLoss(z1, z2, z2.index_select(0, torch::tensor(negative)), o.margin);
    }
  }
  throw std::logic_error("unknown loss");
}

}  // namespace

std::vector<EpochLog> train(SslNet& net, const CropSet& crops, const PositiveLists& positives,
                            const TrainOptions& o,
                            const std::function<void(int, int, int, double, double)>& progress) {
  o.validate();
  setThreads(o.threads);
  if (crops.image_size != o.image_size) {
    throw OptionError("image_size", "the crops were loaded at another size",
                      std::to_string(crops.image_size));
  }
  std::vector<std::int64_t> order = crops.indices(true);
  if (order.size() < 2) {
    throw DataError("positives", 0, "fewer than two training crops", std::to_string(order.size()));
  }
  const std::size_t batch =
      std::min<std::size_t>(static_cast<std::size_t>(o.batch_size), order.size());
  const std::size_t steps = detail::stepsPerEpoch(order.size(), batch);
  const double base_lr = o.learning_rate * static_cast<double>(batch) / 256.0;
  const auto sgd = [&] {
    return torch::optim::SGDOptions(base_lr).momentum(o.momentum).weight_decay(o.weight_decay);
  };
  // With a fixed predictor rate the predictor is a second parameter group, off the schedule,
  // so it stays at base_lr.
  const bool fixed_predictor = o.fixed_predictor_rate && o.loss == Loss::kSimSiam;
  std::vector<torch::optim::OptimizerParamGroup> groups;
  if (fixed_predictor) {
    std::vector<torch::Tensor> scheduled = net->backbone->parameters();
    for (const auto& p : net->projector->parameters()) scheduled.push_back(p);
    groups.emplace_back(std::move(scheduled), std::make_unique<torch::optim::SGDOptions>(sgd()));
    groups.emplace_back(net->predictor->parameters(),
                        std::make_unique<torch::optim::SGDOptions>(sgd()));
  } else {
    groups.emplace_back(net->parameters(), std::make_unique<torch::optim::SGDOptions>(sgd()));
  }
  torch::optim::SGD optimizer(std::move(groups), sgd());
  sim::Rng order_rng(viewSeed(o.seed, -1, 0, 3));
  sim::Rng negatives(viewSeed(o.seed, -1, 0, 4));
  net->train();
  std::vector<EpochLog> log;
  const std::size_t total = steps * static_cast<std::size_t>(o.epochs);
  std::size_t step_done = 0;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    order_rng.shuffle(std::span<std::int64_t>(order));
    const auto start = std::chrono::steady_clock::now();
    double sum = 0.0;
    std::size_t seen = 0;
    for (std::size_t s = 0; s < steps; ++s) {
      const std::size_t begin = s * batch;
      const std::vector<std::int64_t> members(
          order.begin() + static_cast<std::ptrdiff_t>(begin),
          order.begin() + static_cast<std::ptrdiff_t>(std::min(begin + batch, order.size())));
      detail::setCosineRate(optimizer, base_lr, step_done, total, 1);
      const auto [x1, x2] = views(crops, positives, members, o, epoch);
      optimizer.zero_grad();
      const torch::Tensor loss = lossOf(net, x1, x2, o, negatives);
      loss.backward();
      optimizer.step();
      ++step_done;
      sum += loss.item<double>() * static_cast<double>(members.size());
      seen += members.size();
      if (progress) {
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        progress(epoch + 1, static_cast<int>(s + 1), static_cast<int>(steps),
                 sum / static_cast<double>(seen),
                 seconds > 0 ? static_cast<double>(seen) / seconds : 0.0);
      }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    log.push_back({epoch + 1, sum / static_cast<double>(seen),
                   seconds > 0 ? static_cast<double>(seen) / seconds : 0.0});
  }
  net->eval();
  return log;
}

namespace {

json optionsJson(const TrainOptions& o) {
  return {{"loss", std::string(toString(o.loss))},
          {"width", o.width},
          {"image_size", o.image_size},
          {"epochs", o.epochs},
          {"batch_size", o.batch_size},
          {"learning_rate", o.learning_rate},
          {"momentum", o.momentum},
          {"weight_decay", o.weight_decay},
          {"temperature", o.temperature},
          {"margin", o.margin},
          {"positive_probability", o.positive_probability},
          {"fixed_predictor_rate", o.fixed_predictor_rate},
          {"seed", o.seed},
          {"test_fraction", o.split.test_fraction}};
}

}  // namespace

void writeModel(const fs::path& folder, SslNet& net, const ModelInfo& info) {
  torch::save(net, (folder / "model.pt").string());
  json log = json::array();
  std::ostringstream csv;
  csv << "epoch,loss\n";
  eval::Series series{"loss", {}, {}, true};
  for (const EpochLog& e : info.log) {
    log.push_back({{"epoch", e.epoch}, {"loss", e.loss}});
    csv << e.epoch << ',' << io::formatDouble(e.loss) << '\n';
    series.x.push_back(e.epoch);
    series.y.push_back(e.loss);
  }
  const json j = {{"format", "voxmatch-ssl-1"},
                  {"options", optionsJson(info.options)},
                  {"positives", info.positives},
                  {"classes", info.classes},
                  {"loss", log}};
  io::writeFileAtomically(folder / "model.json", j.dump(1) + "\n");
  io::writeFileAtomically(folder / "loss.csv", csv.str());
  if (!series.y.empty()) {
    eval::Chart chart;
    chart.title = std::string(toString(info.options.loss)) + " training loss";
    chart.x_label = "epoch";
    chart.y_label = "loss";
    chart.x_min = 1;
    chart.x_max = std::max(2.0, series.x.back());
    chart.y_min = *std::min_element(series.y.begin(), series.y.end());
    chart.y_max = *std::max_element(series.y.begin(), series.y.end());
    if (chart.y_max - chart.y_min < 1e-6) chart.y_max = chart.y_min + 1e-6;
    chart.series.push_back(series);
    eval::writeChartPng(folder / "loss.png", chart);
  }
}

std::pair<SslNet, ModelInfo> readModel(const fs::path& folder) {
  const fs::path file = folder / "model.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw DataError(file, 0, "no model.json (not a model folder)");
  json j;
  try {
    j = json::parse(io::readFile(file));
  } catch (const json::exception& e) {
    throw DataError(file, 0, "malformed JSON", e.what());
  }
  ModelInfo info;
  try {
    if (j.at("format").get<std::string>() != "voxmatch-ssl-1") {
      throw DataError(file, 0, "format: not a voxmatch model", j.at("format").dump());
    }
    const json& o = j.at("options");
    const auto loss = parseLoss(o.at("loss").get<std::string>());
    if (!loss) throw DataError(file, 0, "options.loss: unknown", o.at("loss").dump());
    info.options.loss = *loss;
    info.options.width = o.at("width").get<double>();
    info.options.image_size = o.at("image_size").get<int>();
    info.options.epochs = o.at("epochs").get<int>();
    info.options.batch_size = o.at("batch_size").get<int>();
    info.options.learning_rate = o.at("learning_rate").get<double>();
    info.options.momentum = o.at("momentum").get<double>();
    info.options.weight_decay = o.at("weight_decay").get<double>();
    info.options.temperature = o.at("temperature").get<double>();
    info.options.margin = o.at("margin").get<double>();
    info.options.positive_probability = o.at("positive_probability").get<double>();
    // Models written before the option existed were trained with the predictor on the schedule.
    info.options.fixed_predictor_rate = o.value("fixed_predictor_rate", false);
    info.options.seed = o.at("seed").get<std::uint64_t>();
    info.options.split.test_fraction = o.at("test_fraction").get<double>();
    info.positives = j.at("positives").get<std::string>();
    info.classes = j.at("classes").get<std::vector<std::string>>();
    for (const json& e : j.at("loss")) {
      info.log.push_back({e.at("epoch").get<int>(), e.at("loss").get<double>(), 0.0});
    }
  } catch (const json::exception& e) {
    throw DataError(file, 0, "expected a voxmatch model description", e.what());
  }
  try {
    info.options.validate();
  } catch (const OptionError& e) {
    throw DataError(file, 0, "options out of range", e.what());
  }
  SslNet net(info.options.loss, info.options.width);
  const fs::path weights = folder / "model.pt";
  if (!fs::is_regular_file(weights, ec)) throw DataError(weights, 0, "missing model weights");
  // libtorch's loader takes whatever shapes the archive holds: compare them with the network's.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const auto& p : net->named_parameters())
    expected.emplace_back(p.key(), p.value().sizes().vec());
  for (const auto& b : net->named_buffers())
    expected.emplace_back(b.key(), b.value().sizes().vec());
  try {
    torch::load(net, weights.string());
    std::size_t k = 0;
    for (const auto& p : net->named_parameters()) {
      if (p.value().sizes().vec() != expected[k++].second) {
        throw DataError(weights, 0, "not the network model.json describes",
                        p.key() + " has another shape");
      }
    }
    for (const auto& b : net->named_buffers()) {
      if (b.value().sizes().vec() != expected[k++].second) {
        throw DataError(weights, 0, "not the network model.json describes",
                        b.key() + " has another shape");
      }
    }
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    what = what.substr(0, what.find('\n'));
    throw DataError(weights, 0, "not the network model.json describes", what);
  }
  net->eval();
  return {net, info};
}

}  // namespace voxmatch::ssl
