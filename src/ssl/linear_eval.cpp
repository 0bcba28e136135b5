#include "voxmatch/ssl/linear_eval.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "sgd_schedule.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/sim/random.hpp"

namespace voxmatch::ssl {
namespace F = torch::nn::functional;

torch::Tensor extractFeatures(ResNet18& backbone, const torch::Tensor& images) {
  torch::NoGradGuard no_grad;
  backbone->eval();
  std::vector<torch::Tensor> parts;
  constexpr std::int64_t kBatch = 256;
  for (std::int64_t i = 0; i < images.size(0); i += kBatch) {
    const auto end = std::min(images.size(0), i + kBatch);
    parts.push_back(backbone->forward(toFloat(images.slice(0, i, end))));
  }
  return torch::cat(parts, 0);
}

torch::Tensor normaliseFeatures(const torch::Tensor& features,
                                const std::vector<std::int64_t>& fit_rows) {
  const torch::Tensor fit = features.index_select(0, torch::tensor(fit_rows));
  const torch::Tensor mean = fit.mean(0, true);
  const torch::Tensor std = fit.std(0, false, true).clamp_min(1e-6);
  return F::normalize((features - mean) / std, F::NormalizeFuncOptions().dim(1));
}

double effectiveRank(const torch::Tensor& features, const std::vector<std::int64_t>& rows) {
  if (rows.size() < 2) throw std::invalid_argument("effectiveRank: two rows at least");
  torch::NoGradGuard no_grad;
  const torch::Tensor x = features.index_select(0, torch::tensor(rows)).to(torch::kDouble);
  const torch::Tensor singular = torch::linalg::svdvals(x - x.mean(0, true), c10::nullopt);
  const double total = singular.sum().item<double>();
  if (!(total > 0.0)) return 1.0;
  const torch::Tensor p = singular / total;
  const torch::Tensor positive = p.masked_select(p > 0.0);
  return std::exp(-(positive * positive.log()).sum().item<double>());
}

std::vector<std::int64_t> labelSubset(const std::vector<std::int64_t>& candidates,
                                      const std::vector<int>& labels, double fraction,
                                      std::uint64_t seed) {
  if (!std::isfinite(fraction) || fraction <= 0.0 || fraction > 1.0) {
    throw OptionError("labels", "each fraction must be in (0, 100] %",
                      io::formatDouble(100.0 * fraction));
  }
  std::map<int, std::vector<std::int64_t>> by_class;
  for (const std::int64_t i : candidates) {
    if (labels[static_cast<std::size_t>(i)] >= 0)
      by_class[labels[static_cast<std::size_t>(i)]].push_back(i);
  }
  std::vector<std::int64_t> chosen;
  sim::Rng rng(seed);
  for (auto& [label, members] : by_class) {
    rng.shuffle(std::span<std::int64_t>(members));
    const auto keep =
        static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(members.size()) - 1e-9));
    chosen.insert(chosen.end(), members.begin(),
                  members.begin() + static_cast<std::ptrdiff_t>(std::max<std::size_t>(1, keep)));
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

torch::Tensor LinearClassifier::predict(const torch::Tensor& features) const {
  torch::NoGradGuard no_grad;
  return (torch::matmul(features, weight) + bias).argmax(1);
}

namespace {

LinearClassifier fitOnce(const torch::Tensor& x, const torch::Tensor& y, int classes,
                         double penalty, int iterations) {
  torch::Tensor w = torch::zeros({x.size(1), classes}, torch::requires_grad());
  torch::Tensor b = torch::zeros({classes}, torch::requires_grad());
  torch::optim::LBFGS optimizer(
      {w, b}, torch::optim::LBFGSOptions(1.0).max_iter(iterations).line_search_fn("strong_wolfe"));
  const auto closure = [&] {
    optimizer.zero_grad();
    torch::Tensor loss = F::cross_entropy(torch::matmul(x, w) + b, y) + penalty * w.pow(2).sum();
    loss.backward();
    return loss;
  };
  optimizer.step(closure);
  return {w.detach(), b.detach(), penalty};
}

}  // namespace

LinearClassifier fitLogistic(const torch::Tensor& features, const std::vector<int>& labels,
                             const std::vector<std::int64_t>& rows, int classes,
                             const LogisticOptions& options, std::uint64_t seed) {
  if (rows.empty()) throw std::invalid_argument("fitLogistic: no rows");
  const auto select = [&](const std::vector<std::int64_t>& r) {
    std::vector<std::int64_t> y;
    for (const std::int64_t i : r) y.push_back(labels[static_cast<std::size_t>(i)]);
    return std::make_pair(features.index_select(0, torch::tensor(r)), torch::tensor(y));
  };
  std::map<int, std::vector<std::int64_t>> by_class;
  for (const std::int64_t i : rows) by_class[labels[static_cast<std::size_t>(i)]].push_back(i);
  std::size_t smallest = rows.size();
  for (const auto& [label, members] : by_class) smallest = std::min(smallest, members.size());
  const int folds =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(options.folds), smallest));
  double best_penalty = options.penalties[options.penalties.size() / 2];
  if (folds >= 2 && options.penalties.size() > 1) {
    // Stratified folds: each class's members dealt round-robin after a seeded shuffle.
    std::vector<int> fold_of(features.size(0), -1);
    sim::Rng rng(seed);
    for (auto& [label, members] : by_class) {
      std::vector<std::int64_t> shuffled = members;
      rng.shuffle(std::span<std::int64_t>(shuffled));
      for (std::size_t k = 0; k < shuffled.size(); ++k) {
        fold_of[static_cast<std::size_t>(shuffled[k])] =
            static_cast<int>(k % static_cast<std::size_t>(folds));
      }
    }
    double best_score = -1.0;
    for (const double penalty : options.penalties) {
      double correct = 0.0;
      for (int f = 0; f < folds; ++f) {
        std::vector<std::int64_t> fit_rows, held;
        for (const std::int64_t i : rows)
          (fold_of[static_cast<std::size_t>(i)] == f ? held : fit_rows).push_back(i);
        const auto [xf, yf] = select(fit_rows);
        const LinearClassifier c = fitOnce(xf, yf, classes, penalty, options.iterations);
        const auto [xh, yh] = select(held);
        correct += c.predict(xh).eq(yh).sum().item<double>();
      }
      if (correct > best_score) {
        best_score = correct;
        best_penalty = penalty;
      }
    }
  }
  const auto [x, y] = select(rows);
  return fitOnce(x, y, classes, best_penalty, options.iterations);
}

Accuracy accuracy(const torch::Tensor& predicted, const std::vector<int>& truth,
                  const std::vector<std::int64_t>& rows) {
  Accuracy a;
  std::map<int, std::pair<std::size_t, std::size_t>> per_class;  // correct, total
  const auto p = predicted.accessor<std::int64_t, 1>();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const int t = truth[static_cast<std::size_t>(rows[k])];
    if (t < 0) continue;
    const bool right = p[static_cast<std::int64_t>(k)] == t;
    auto& c = per_class[t];
    c.first += right ? 1 : 0;
    ++c.second;
    a.top1 += right ? 1.0 : 0.0;
    ++a.count;
  }
  if (a.count == 0) return a;
  a.top1 /= static_cast<double>(a.count);
  for (const auto& [label, c] : per_class) {
    a.balanced_top1 += static_cast<double>(c.first) / static_cast<double>(c.second);
  }
  a.balanced_top1 /= static_cast<double>(per_class.size());
  return a;
}

torch::Tensor supervisedPredictions(const CropSet& crops, const std::vector<int>& labels,
                                    const std::vector<std::int64_t>& rows, int classes,
                                    const std::vector<std::int64_t>& test_rows,
                                    const SupervisedOptions& o) {
  if (rows.size() < 2) throw std::invalid_argument("supervisedPredictions: two rows at least");
  torch::manual_seed(o.seed);
  ResNet18 backbone(o.width);
  torch::nn::Linear head(backbone->featureDim(), classes);
  std::vector<torch::Tensor> parameters = backbone->parameters();
  for (const auto& p : head->parameters()) parameters.push_back(p);
  const std::size_t batch =
      std::min<std::size_t>(static_cast<std::size_t>(o.batch_size), rows.size());
  const std::size_t steps = detail::stepsPerEpoch(rows.size(), batch);
  const double base_lr = o.learning_rate * static_cast<double>(batch) / 256.0;
  torch::optim::SGD optimizer(parameters,
                              torch::optim::SGDOptions(base_lr).momentum(0.9).weight_decay(5e-4));
  std::vector<std::int64_t> order = rows;
  sim::Rng order_rng(viewSeed(o.seed, -1, 0, 5));
  const std::size_t total = steps * static_cast<std::size_t>(o.epochs);
  std::size_t done = 0;
  backbone->train();
  head->train();
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    order_rng.shuffle(std::span<std::int64_t>(order));
    for (std::size_t s = 0; s < steps; ++s) {
      std::vector<torch::Tensor> images;
      std::vector<std::int64_t> targets;
      for (std::size_t k = s * batch; k < std::min(order.size(), (s + 1) * batch); ++k) {
        const std::int64_t i = order[k];
        images.push_back(augment(toFloat(crops.images[i]), crops.image_size, o.augment,
                                 viewSeed(o.seed, epoch, i, 6)));
        targets.push_back(labels[static_cast<std::size_t>(i)]);
      }
      detail::setCosineRate(optimizer, base_lr, done++, total);
      optimizer.zero_grad();
      const torch::Tensor loss = F::cross_entropy(
          head->forward(backbone->forward(torch::stack(images))), torch::tensor(targets));
      loss.backward();
      optimizer.step();
    }
  }
  backbone->eval();
  head->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor test_images = crops.images.index_select(0, torch::tensor(test_rows));
  return head->forward(extractFeatures(backbone, test_images)).argmax(1);
}

}  // namespace voxmatch::ssl
