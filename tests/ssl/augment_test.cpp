#include "voxmatch/ssl/augment.hpp"

#include "test_util.hpp"

namespace voxmatch::ssl {
namespace {

torch::Tensor gradientImage() {
  // Channels differ, and every pixel differs from its mirror image.
  return torch::stack({torch::linspace(0, 1, 16).repeat({16, 1}),
                       torch::linspace(0, 1, 16).unsqueeze(1).repeat({1, 16}),
                       torch::full({16, 16}, 0.3)});
}

TEST(Augment, DeterministicPerSeedWithShapeAndRange) {
  const torch::Tensor image = gradientImage();
  const AugmentOptions o;
  const torch::Tensor a = augment(image, 8, o, 7);
  EXPECT_TRUE(torch::equal(a, augment(image, 8, o, 7)));
  EXPECT_FALSE(torch::equal(a, augment(image, 8, o, 8)));
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const torch::Tensor v = augment(image, 12, o, seed);
    ASSERT_EQ(v.sizes(), (std::vector<std::int64_t>{3, 12, 12}));
    EXPECT_GE(v.min().item<double>(), 0.0);
    EXPECT_LE(v.max().item<double>(), 1.0);
  }
  EXPECT_NE(viewSeed(1, 0, 5, 0), viewSeed(1, 0, 5, 1));
  EXPECT_NE(viewSeed(1, 0, 5, 0), viewSeed(1, 1, 5, 0));
  EXPECT_EQ(viewSeed(3, 2, 9, 1), viewSeed(3, 2, 9, 1));
}

TEST(Augment, EachTransformDoesWhatItSays) {
  const torch::Tensor image = gradientImage();
  AugmentOptions none;
  none.min_scale = 1.0;  // the whole image (no crop of area 1 has another aspect)
  none.flip = 0.0;
  none.jitter = 0.0;
  none.grayscale = 0.0;
  EXPECT_TRUE(torch::allclose(augment(image, 16, none, 1), image, 1e-5, 1e-6));
  AugmentOptions flip = none;
  flip.flip = 1.0;
  EXPECT_TRUE(torch::allclose(augment(image, 16, flip, 1), image.flip({2}), 1e-5, 1e-6));
  AugmentOptions gray = none;
  gray.grayscale = 1.0;
  const torch::Tensor g = augment(image, 16, gray, 1);
  EXPECT_TRUE(torch::equal(g[0], g[1]));
  EXPECT_TRUE(torch::equal(g[1], g[2]));
  AugmentOptions bad;
  bad.flip = 1.5;
  EXPECT_THROW(bad.validate(), OptionError);
  bad = AugmentOptions{};
  bad.min_scale = 0.0;
  EXPECT_THROW(bad.validate(), OptionError);
}

}  // namespace
}  // namespace voxmatch::ssl
