#include "voxmatch/ssl/model.hpp"

#include <cmath>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::ssl {
namespace nn = torch::nn;

std::string_view toString(Loss loss) {
  switch (loss) {
    case Loss::kSimClr:
      return "simclr";
    case Loss::kSimSiam:
      return "simsiam";
    case Loss::kTriplet:
      return "triplet";
  }
  return "simsiam";
}

std::optional<Loss> parseLoss(std::string_view text) {
  for (const Loss l : {Loss::kSimClr, Loss::kSimSiam, Loss::kTriplet}) {
    if (toString(l) == text) return l;
  }
  return std::nullopt;
}

BasicBlockImpl::BasicBlockImpl(std::int64_t in, std::int64_t out, std::int64_t stride) {
  conv1 = register_module(
      "conv1", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
  bn1 = register_module("bn1", nn::BatchNorm2d(out));
  conv2 =
      register_module("conv2", nn::Conv2d(nn::Conv2dOptions(out, out, 3).padding(1).bias(false)));
  bn2 = register_module("bn2", nn::BatchNorm2d(out));
  if (stride != 1 || in != out) {
    shortcut = register_module(
        "shortcut", nn::Conv2d(nn::Conv2dOptions(in, out, 1).stride(stride).bias(false)));
    shortcut_bn = register_module("shortcut_bn", nn::BatchNorm2d(out));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1(conv1(x)));
  y = bn2(conv2(y));
  return torch::relu(y + (shortcut ? shortcut_bn(shortcut(x)) : x));
}

ResNet18Impl::ResNet18Impl(double width) {
  if (!std::isfinite(width) || width < 0.0625 || width > 2.0) {
    throw OptionError("width", "must be in [0.0625, 2] (1: the standard ResNet-18)",
                      io::formatDouble(width));
  }
  const auto channels = [&](int base) {
    return std::max<std::int64_t>(4, std::llround(base * width));
  };
  body = nn::Sequential();
  body->push_back(nn::Conv2d(nn::Conv2dOptions(3, channels(64), 3).padding(1).bias(false)));
  body->push_back(nn::BatchNorm2d(channels(64)));
  body->push_back(nn::ReLU());
  std::int64_t in = channels(64);
  const int bases[4] = {64, 128, 256, 512};
  for (int stage = 0; stage < 4; ++stage) {
    for (int block = 0; block < 2; ++block) {
      const std::int64_t out = channels(bases[stage]);
      body->push_back(BasicBlock(in, out, block == 0 && stage > 0 ? 2 : 1));
      in = out;
    }
  }
  body->push_back(nn::AdaptiveAvgPool2d(nn::AdaptiveAvgPool2dOptions(1)));
  body->push_back(nn::Flatten());
  feature_dim = in;
  register_module("body", body);
}

torch::Tensor ResNet18Impl::forward(const torch::Tensor& x) { return body->forward(x); }

SslNetImpl::SslNetImpl(Loss loss, double width) {
  backbone = register_module("backbone", ResNet18(width));
  const std::int64_t f = backbone->featureDim();
  projector = nn::Sequential(nn::Linear(f, f), nn::BatchNorm1d(f), nn::ReLU(), nn::Linear(f, 128));
  if (loss == Loss::kSimSiam) projector->push_back(nn::BatchNorm1d(128));
  register_module("projector", projector);
  predictor = nn::Sequential();
  if (loss == Loss::kSimSiam) {
    predictor =
        nn::Sequential(nn::Linear(128, 64), nn::BatchNorm1d(64), nn::ReLU(), nn::Linear(64, 128));
  }
  register_module("predictor", predictor);
}

}  // namespace voxmatch::ssl
