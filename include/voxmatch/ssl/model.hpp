#pragma once
// The networks: a ResNet-18 with a small-image stem (one 3 × 3 convolution, stride 1, no max
// pooling, as for 32–64 px inputs) whose stage widths are 64, 128, 256 and 512 times
// `width`; a projector (Linear–BN–ReLU–Linear to 128; SimSiam adds BN at its output) and,
// for SimSiam, a predictor 128 → 64 → 128.

#include <torch/torch.h>

#include <optional>
#include <string>
#include <string_view>

namespace voxmatch::ssl {

enum class Loss { kSimClr, kSimSiam, kTriplet };
[[nodiscard]] std::string_view toString(Loss loss);
/// simclr, simsiam or triplet; std::nullopt otherwise.
[[nodiscard]] std::optional<Loss> parseLoss(std::string_view text);

struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(std::int64_t in, std::int64_t out, std::int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, shortcut{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr}, shortcut_bn{nullptr};
};
TORCH_MODULE(BasicBlock);

/// ResNet-18 to its pooled features, [N, 3, S, S] → [N, featureDim()].
struct ResNet18Impl : torch::nn::Module {
  /// Throws OptionError("width") outside [0.0625, 2].
  explicit ResNet18Impl(double width);
  torch::Tensor forward(const torch::Tensor& x);
  [[nodiscard]] std::int64_t featureDim() const { return feature_dim; }
  torch::nn::Sequential body{nullptr};
  std::int64_t feature_dim = 0;
};
TORCH_MODULE(ResNet18);

/// Backbone and heads of one self-supervised run.
struct SslNetImpl : torch::nn::Module {
  SslNetImpl(Loss loss, double width);
  ResNet18 backbone{nullptr};
  torch::nn::Sequential projector{nullptr};
  torch::nn::Sequential predictor{nullptr};  ///< SimSiam only (empty otherwise)
};
TORCH_MODULE(SslNet);

}  // namespace voxmatch::ssl
