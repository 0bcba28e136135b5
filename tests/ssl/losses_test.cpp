#include "voxmatch/ssl/losses.hpp"

#include <cmath>

#include "test_util.hpp"

namespace voxmatch::ssl {
namespace {

TEST(Losses, NtXentOnTwoPairsByHand) {
  // a1 = b1 = (1, 0), a2 = b2 = (0, 1), τ = 1: each embedding's positive has cos 1, its two
  // negatives cos 0, so every term is −log(e / (e + 2)).
  const torch::Tensor z = torch::tensor({{1.0f, 0.0f}, {0.0f, 1.0f}});
  EXPECT_NEAR(ntXentLoss(z, z, 1.0).item<double>(), std::log(1.0 + 2.0 / std::exp(1.0)), 1e-6);
  // τ = 0.5 doubles every logit.
  EXPECT_NEAR(ntXentLoss(z, z, 0.5).item<double>(), std::log(1.0 + 2.0 / std::exp(2.0)), 1e-6);
  // Scale does not matter (the embeddings are normalised).
  EXPECT_NEAR(ntXentLoss(3 * z, z, 1.0).item<double>(), std::log(1.0 + 2.0 / std::exp(1.0)), 1e-6);
  EXPECT_THROW((void)ntXentLoss(z.slice(0, 0, 1), z.slice(0, 0, 1), 1.0), std::invalid_argument);
}

TEST(Losses, SimSiamIsMinusOneForAgreeingVectorsAndStopsTheGradient) {
  const torch::Tensor p = torch::tensor({{1.0f, 2.0f}, {-1.0f, 0.5f}}).requires_grad_();
  const torch::Tensor z = torch::tensor({{2.0f, 4.0f}, {-2.0f, 1.0f}}).requires_grad_();
  const torch::Tensor loss = simSiamLoss(p, p, z, z);
  EXPECT_NEAR(loss.item<double>(), -1.0, 1e-6);
  const torch::Tensor orthogonal =
      simSiamLoss(torch::tensor({{1.0f, 0.0f}}), torch::tensor({{1.0f, 0.0f}}),
                  torch::tensor({{0.0f, 1.0f}}), torch::tensor({{0.0f, 1.0f}}));
  EXPECT_NEAR(orthogonal.item<double>(), 0.0, 1e-6);
  // Gradient reaches the predictions, not the stopped targets.
  const torch::Tensor q = torch::tensor({{1.0f, 0.0f}}).requires_grad_();
  const torch::Tensor t = torch::tensor({{0.6f, 0.8f}}).requires_grad_();
  simSiamLoss(q, q, t, t).backward();
  ASSERT_TRUE(q.grad().defined());
  EXPECT_GT(q.grad().abs().sum().item<double>(), 0.0);
  EXPECT_FALSE(t.grad().defined());
}

TEST(Losses, TripletHingeByHand) {
  const torch::Tensor x = torch::tensor({{1.0f, 0.0f}});
  const torch::Tensor y = torch::tensor({{0.0f, 1.0f}});
  EXPECT_NEAR(tripletLoss(x, x, y, 0.3).item<double>(), 0.0, 1e-6);  // 0 − 1 + 0.3 < 0
  EXPECT_NEAR(tripletLoss(x, y, x, 0.3).item<double>(), 1.3, 1e-6);  // 1 − 0 + 0.3
  EXPECT_NEAR(tripletLoss(x, y, y, 0.3).item<double>(), 0.3, 1e-6);  // equal distances
}

}  // namespace
}  // namespace voxmatch::ssl
