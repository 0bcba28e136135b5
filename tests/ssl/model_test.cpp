#include "voxmatch/ssl/model.hpp"

#include "test_util.hpp"
#include "voxmatch/ssl/losses.hpp"

namespace voxmatch::ssl {
namespace {

TEST(Model, ResNetWidthsAndShapes) {
  for (const double width : {0.0625, 0.25, 1.0}) {
    ResNet18 net(width);
    EXPECT_EQ(net->featureDim(), static_cast<std::int64_t>(512 * width));
    net->eval();
    const torch::Tensor f = net->forward(torch::rand({2, 3, 16, 16}));
    EXPECT_EQ(f.sizes(), (std::vector<std::int64_t>{2, net->featureDim()}));
  }
  EXPECT_THROW(ResNet18(0.01), OptionError);
  EXPECT_THROW(ResNet18(3.0), OptionError);
  EXPECT_EQ(parseLoss("simclr"), Loss::kSimClr);
  EXPECT_EQ(parseLoss("triplet"), Loss::kTriplet);
  EXPECT_FALSE(parseLoss("byol").has_value());
  EXPECT_EQ(toString(Loss::kSimSiam), "simsiam");
}

TEST(Model, GradientsReachEveryParameter) {
  torch::manual_seed(3);
  SslNet net(Loss::kSimSiam, 0.0625);
  net->train();
  const torch::Tensor x1 = torch::rand({4, 3, 16, 16}), x2 = torch::rand({4, 3, 16, 16});
  const torch::Tensor z1 = net->projector->forward(net->backbone->forward(x1));
  const torch::Tensor z2 = net->projector->forward(net->backbone->forward(x2));
  simSiamLoss(net->predictor->forward(z1), net->predictor->forward(z2), z1, z2).backward();
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
  // Only SimSiam has a predictor.
  EXPECT_TRUE(SslNet(Loss::kSimClr, 0.0625)->predictor->is_empty());
}

}  // namespace
}  // namespace voxmatch::ssl
