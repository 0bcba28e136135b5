#pragma once
// The three self-supervised objectives of the paper, on a batch of N pairs of views.

#include <torch/torch.h>

namespace voxmatch::ssl {

/// SimCLR's NT-Xent: z1, z2 [N, D] (the projections of the two views; normalised here).
/// Each of the 2N embeddings has its pair as the positive and the other 2N − 2 as negatives;
/// the mean cross-entropy over all 2N with logits cos / temperature. Needs N ≥ 2.
[[nodiscard]] torch::Tensor ntXentLoss(const torch::Tensor& z1, const torch::Tensor& z2,
                                       double temperature);

/// SimSiam: −½ [cos(p1, sg(z2)) + cos(p2, sg(z1))], averaged over the batch; sg stops the
/// gradient (no gradient reaches z1 or z2 through this loss). −1 when p and z agree.
[[nodiscard]] torch::Tensor simSiamLoss(const torch::Tensor& p1, const torch::Tensor& p2,
                                        const torch::Tensor& z1, const torch::Tensor& z2);

/// Triplet loss with cosine distance d = 1 − cos: mean max(0, d(a, p) − d(a, n) + margin).
[[nodiscard]] torch::Tensor tripletLoss(const torch::Tensor& anchor, const torch::Tensor& positive,
                                        const torch::Tensor& negative, double margin);

}  // namespace voxmatch::ssl
