#include "voxmatch/sim/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace voxmatch::sim {
namespace {

std::vector<std::uint64_t> bits(Rng& rng, int n) {
  std::vector<std::uint64_t> out;
  for (int i = 0; i < n; ++i) {
    // uniform() carries 53 random bits; scale them back to an integer to compare exactly.
    out.push_back(static_cast<std::uint64_t>(rng.uniform() * 9007199254740992.0));
  }
  return out;
}

TEST(Rng, SameSeedGivesSameSequence) {
  Rng a(42);
  Rng b(42);
  EXPECT_EQ(bits(a, 100), bits(b, 100));
}

TEST(Rng, DifferentSeedsGiveDifferentSequences) {
  Rng a(42);
  Rng b(43);
  EXPECT_NE(bits(a, 100), bits(b, 100));
}

TEST(Rng, FixedSeedIsPortable) {
  // std::mt19937_64 is fixed by the standard: its 10000th output for the default seed
  // 5489 is 9981545732273789042. uniform() keeps the top 53 bits.
  Rng rng(5489);
  for (int i = 0; i < 9999; ++i) (void)rng.uniform();
  EXPECT_EQ(rng.uniform(), static_cast<double>(9981545732273789042ULL >> 11) / 9007199254740992.0);
}

TEST(Rng, ForStreamIsReproducible) {
  Rng a = Rng::forStream(7, 3);
  Rng b = Rng::forStream(7, 3);
  EXPECT_EQ(bits(a, 100), bits(b, 100));
}

TEST(Rng, ForStreamStreamsDiffer) {
  std::vector<std::vector<std::uint64_t>> streams;
  for (std::uint64_t i = 0; i < 8; ++i) {
    Rng rng = Rng::forStream(7, i);
    streams.push_back(bits(rng, 20));
  }
  for (std::size_t i = 0; i < streams.size(); ++i) {
    for (std::size_t j = i + 1; j < streams.size(); ++j) {
      EXPECT_NE(streams[i], streams[j]) << "streams " << i << " and " << j;
      // They differ from the first draw on.
      EXPECT_NE(streams[i][0], streams[j][0]);
    }
  }
  // The stream also depends on the seed, and stream 0 is not the plain seed's sequence.
  Rng s7 = Rng::forStream(7, 0);
  Rng s8 = Rng::forStream(8, 0);
  Rng plain(7);
  const auto first = bits(s7, 20);
  EXPECT_NE(first, bits(s8, 20));
  EXPECT_NE(first, bits(plain, 20));
}

TEST(Rng, UniformStaysInHalfOpenRange) {
  Rng rng(1);
  double lo_seen = 1e9;
  double hi_seen = -1e9;
  for (int i = 0; i < 20000; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double x = rng.uniform(-2.5, 4.0);
    ASSERT_GE(x, -2.5);
    ASSERT_LT(x, 4.0);
    lo_seen = std::min(lo_seen, x);
    hi_seen = std::max(hi_seen, x);
  }
  // 20000 draws cover the range nearly to both ends.
  EXPECT_LT(lo_seen, -2.49);
  EXPECT_GT(hi_seen, 3.99);
}

TEST(Rng, UniformMeanIsMidpoint) {
  Rng rng(2);
  double sum = 0.0;
  const int n = 50000;
  for (int i = 0; i < n; ++i) sum += rng.uniform(10.0, 20.0);
  EXPECT_NEAR(sum / n, 15.0, 0.05);
}

TEST(Rng, IntegerIsInclusiveAndHitsBothEnds) {
  Rng rng(3);
  std::array<int, 7> counts{};
  const int n = 70000;
  for (int i = 0; i < n; ++i) {
    const std::int64_t k = rng.integer(-3, 3);
    ASSERT_GE(k, -3);
    ASSERT_LE(k, 3);
    ++counts[static_cast<std::size_t>(k + 3)];
  }
  for (std::size_t i = 0; i < counts.size(); ++i) {
    // Uniform: 10000 each; allow 5 %.
    EXPECT_NEAR(counts[i], n / 7, 500) << "value " << static_cast<int>(i) - 3;
  }
}

TEST(Rng, IntegerWithSingleValueRange) {
  Rng rng(4);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(rng.integer(5, 5), 5);
}

TEST(Rng, NormalHasRequestedMeanAndStddev) {
  Rng rng(5);
  const int n = 50000;
  const double mean = 2.0;
  const double stddev = 0.5;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal(mean, stddev);
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum_sq += x * x;
  }
  const double sample_mean = sum / n;
  const double sample_var = sum_sq / n - sample_mean * sample_mean;
  EXPECT_NEAR(sample_mean, mean, 0.01);  // the standard error is 0.0022
  EXPECT_NEAR(std::sqrt(sample_var), stddev, 0.02 * stddev);
}

TEST(Rng, NormalDefaultsToStandardAndIsSymmetric) {
  Rng rng(6);
  const int n = 50000;
  int below = 0;
  int within_one = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    if (x < 0) ++below;
    if (std::abs(x) < 1.0) ++within_one;
  }
  EXPECT_NEAR(static_cast<double>(below) / n, 0.5, 0.01);
  EXPECT_NEAR(static_cast<double>(within_one) / n, 0.6827, 0.01);
}

TEST(Rng, BernoulliFrequencyFollowsP) {
  Rng rng(7);
  const int n = 50000;
  int hits = 0;
  for (int i = 0; i < n; ++i) hits += rng.bernoulli(0.3) ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(hits) / n, 0.3, 0.01);
  for (int i = 0; i < 100; ++i) {
    EXPECT_FALSE(rng.bernoulli(0.0));
    EXPECT_TRUE(rng.bernoulli(1.0));
  }
}

TEST(Rng, WeightedNeverPicksZeroWeight) {
  Rng rng(8);
  const std::array<double, 5> weights = {0.0, 2.0, 0.0, 1.0, 0.0};
  for (int i = 0; i < 20000; ++i) {
    const std::size_t k = rng.weighted(weights);
    ASSERT_TRUE(k == 1 || k == 3) << k;
  }
}

TEST(Rng, WeightedFrequenciesFollowWeights) {
  Rng rng(9);
  const std::array<double, 4> weights = {1.0, 2.0, 3.0, 4.0};
  std::array<int, 4> counts{};
  const int n = 50000;
  for (int i = 0; i < n; ++i) ++counts[rng.weighted(weights)];
  for (std::size_t i = 0; i < counts.size(); ++i) {
    EXPECT_NEAR(static_cast<double>(counts[i]) / n, weights[i] / 10.0, 0.01) << "index " << i;
  }
}

TEST(Rng, WeightedWithOneNonZeroWeightAlwaysPicksIt) {
  Rng rng(10);
  const std::array<double, 3> weights = {0.0, 0.0, 0.7};
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(rng.weighted(weights), 2u);
}

TEST(Rng, ShuffleIsFisherYatesOverTheSameDraws) {
  std::vector<int> items = {0, 1, 2, 3, 4, 5, 6, 7};
  Rng a(42);
  a.shuffle(std::span<int>(items));
  std::vector<int> expected = {0, 1, 2, 3, 4, 5, 6, 7};
  Rng b(42);
  for (std::size_t k = expected.size() - 1; k > 0; --k) {
    std::swap(expected[k],
              expected[static_cast<std::size_t>(b.integer(0, static_cast<std::int64_t>(k)))]);
  }
  EXPECT_EQ(items, expected);
  std::vector<int> sorted = items;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  std::vector<int> none, one = {9};
  a.shuffle(std::span<int>(none));
  a.shuffle(std::span<int>(one));
  EXPECT_EQ(one, std::vector<int>{9});
}

}  // namespace
}  // namespace voxmatch::sim
