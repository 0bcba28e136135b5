#pragma once
// What the SSL trainer and the supervised baseline share: batches per epoch and the cosine
// learning-rate schedule of their SGD.

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>

namespace voxmatch::ssl::detail {

/// Batches per epoch over `items` in batches of `batch`; a last batch of one is dropped (batch
/// normalisation cannot take it).
[[nodiscard]] inline std::size_t stepsPerEpoch(std::size_t items, std::size_t batch) {
  return items / batch + (items % batch >= 2 ? 1 : 0);
}

/// Sets the rate of the first `groups` parameter groups (all by default) to
/// ½ base (1 + cos(π step / total)); the groups after them keep the rate they have.
inline void setCosineRate(torch::optim::SGD& optimizer, double base, std::size_t step,
                          std::size_t total, std::size_t groups = SIZE_MAX) {
  const double rate =
      0.5 * base *
      (1.0 + std::cos(std::numbers::pi * static_cast<double>(step) / static_cast<double>(total)));
  auto& all = optimizer.param_groups();
  for (std::size_t g = 0; g < std::min(groups, all.size()); ++g) {
    static_cast<torch::optim::SGDOptions&>(all[g].options()).lr(rate);
  }
}

}  // namespace voxmatch::ssl::detail
