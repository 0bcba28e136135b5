#include "voxmatch/core/id_index.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <unordered_map>
#include <vector>

namespace voxmatch {
namespace {

using Index = IdIndex<FrameId>;

TEST(IdIndex, AnIdRunCountingUpByOneFromAnyStart) {
  Index index;
  EXPECT_FALSE(index.find(FrameId(0)));
  for (std::int64_t id = 7; id < 12; ++id) EXPECT_TRUE(index.add(FrameId(id)));
  EXPECT_EQ(index.size(), 5u);
  EXPECT_EQ(index.find(FrameId(7)), 0u);
  EXPECT_EQ(index.find(FrameId(11)), 4u);
  EXPECT_FALSE(index.find(FrameId(6)));
  EXPECT_FALSE(index.find(FrameId(12)));
  EXPECT_FALSE(index.add(FrameId(9)));  // a duplicate inside the run
  EXPECT_EQ(index.size(), 5u);
  EXPECT_TRUE(index.contains(FrameId(10)));
}

TEST(IdIndex, IdsOutOfTheRunKeepEveryPosition) {
  Index index;
  const std::vector<std::int64_t> ids = {0, 1, 2, 10, 3, -5, 4};
  for (const std::int64_t id : ids) EXPECT_TRUE(index.add(FrameId(id)));
  for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(index.find(FrameId(ids[i])), i);
  EXPECT_FALSE(index.find(FrameId(5)));
  EXPECT_FALSE(index.add(FrameId(1)));   // from the run, after it ended
  EXPECT_FALSE(index.add(FrameId(10)));  // from the table
  EXPECT_TRUE(index.add(FrameId(5)));
  EXPECT_EQ(index.find(FrameId(5)), 7u);
  EXPECT_EQ(index.size(), 8u);
}

TEST(IdIndex, TheExtremesOfTheIdRangeDoNotWrapAround) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  Index index;
  EXPECT_TRUE(index.add(FrameId(kMax - 1)));
  EXPECT_TRUE(index.add(FrameId(kMax)));
  EXPECT_FALSE(index.find(FrameId(kMin)));  // kMax + 1 wraps to kMin: not in the run
  EXPECT_TRUE(index.add(FrameId(kMin)));    // so it starts the table
  EXPECT_EQ(index.find(FrameId(kMin)), 2u);
  EXPECT_EQ(index.find(FrameId(kMax)), 1u);
  EXPECT_FALSE(index.find(FrameId(0)));
  Index low;
  EXPECT_TRUE(low.add(FrameId(kMin)));
  EXPECT_FALSE(low.find(FrameId(kMax)));
  EXPECT_TRUE(low.add(FrameId(kMin + 1)));
  EXPECT_EQ(low.find(FrameId(kMin + 1)), 1u);
}

TEST(IdIndex, AgreesWithAHashMapOnRandomSequences) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    Index index;
    std::unordered_map<std::int64_t, std::size_t> reference;
    std::int64_t next = static_cast<std::int64_t>(rng() % 100) - 50;
    const int run = static_cast<int>(rng() % 40);
    for (int k = 0; k < 60; ++k) {
      // A run counting up, then ids anywhere near it, duplicates included.
      const std::int64_t id = k < run ? next++ : static_cast<std::int64_t>(rng() % 120) - 60;
      const bool fresh = reference.emplace(id, reference.size()).second;
      ASSERT_EQ(index.add(FrameId(id)), fresh) << "trial " << trial << " id " << id;
    }
    ASSERT_EQ(index.size(), reference.size());
    for (std::int64_t id = -70; id < 70; ++id) {
      const auto it = reference.find(id);
      const std::optional<std::size_t> expected =
          it == reference.end() ? std::nullopt : std::optional<std::size_t>(it->second);
      ASSERT_EQ(index.find(FrameId(id)), expected) << "trial " << trial << " id " << id;
    }
  }
}

}  // namespace
}  // namespace voxmatch
