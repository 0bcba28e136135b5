#pragma once
// What the SSL trainer and the supervised baseline share: batches per epoch and the cosine
// learning-rate schedule of their SGD.

#include <torch/torch.h>

#include <cmath>
#include <cstddef>
#include <numbers>

namespace voxmatch::ssl::detail {

/// Batches per epoch over `items` in batches of `batch`; a last batch of one is dropped (batch
/// normalisation cannot take it).
[[nodiscard]] inline std::size_t stepsPerEpoch(std::size_t items, std::size_t batch) {
  return items / batch + (items % batch >= 2 ? 1 : 0);
}

/// Sets every parameter group's rate to ½ base (1 + cos(π step / total)).
inline void setCosineRate(torch::optim::SGD& optimizer, double base, std::size_t step,
                          std::size_t total) {
  const double rate =
      0.5 * base *
      (1.0 + std::cos(std::numbers::pi * static_cast<double>(step) / static_cast<double>(total)));
  for (auto& group : optimizer.param_groups()) {
    static_cast<torch::optim::SGDOptions&>(group.options()).lr(rate);
  }
}

}  // namespace voxmatch::ssl::detail
