#include "voxmatch/ssl/losses.hpp"

#include <stdexcept>

namespace voxmatch::ssl {
namespace F = torch::nn::functional;

torch::Tensor ntXentLoss(const torch::Tensor& z1, const torch::Tensor& z2, double temperature) {
  const std::int64_t n = z1.size(0);
  if (n < 2 || z2.size(0) != n) throw std::invalid_argument("ntXentLoss: N >= 2 pairs");
  if (!(temperature > 0.0)) throw std::invalid_argument("ntXentLoss: temperature > 0");
  const torch::Tensor z = F::normalize(torch::cat({z1, z2}, 0), F::NormalizeFuncOptions().dim(1));
  torch::Tensor logits = torch::matmul(z, z.t()) / temperature;
  // An embedding is never its own negative.
  logits = logits.masked_fill(torch::eye(2 * n, torch::kBool), -1e9);
  const torch::Tensor target =
      torch::cat({torch::arange(n, 2 * n), torch::arange(0, n)}).to(torch::kLong);
  return F::cross_entropy(logits, target);
}

torch::Tensor simSiamLoss(const torch::Tensor& p1, const torch::Tensor& p2, const torch::Tensor& z1,
                          const torch::Tensor& z2) {
  const auto cosine = [](const torch::Tensor& p, const torch::Tensor& z) {
    return F::cosine_similarity(p, z.detach(), F::CosineSimilarityFuncOptions().dim(1)).mean();
  };
  return -0.5 * (cosine(p1, z2) + cosine(p2, z1));
}

torch::Tensor tripletLoss(const torch::Tensor& anchor, const torch::Tensor& positive,
                          const torch::Tensor& negative, double margin) {
  const auto distance = [](const torch::Tensor& a, const torch::Tensor& b) {
    return 1.0 - F::cosine_similarity(a, b, F::CosineSimilarityFuncOptions().dim(1));
  };
  return torch::relu(distance(anchor, positive) - distance(anchor, negative) + margin).mean();
}

}  // namespace voxmatch::ssl
