#include "voxmatch/mining/miner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "voxmatch/core/error.hpp"
#include "voxmatch/mining/pair_io.hpp"
#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::mining {
namespace {

std::vector<Episode> tinyHomes(int n) {
  sim::SimulatorOptions o = sim::SimulatorOptions::preset(sim::Preset::kTiny);
  std::vector<Episode> episodes;
  for (int i = 0; i < n; ++i) episodes.push_back(sim::simulateHome(o, i).episode);
  return episodes;
}

TEST(MineDataset, SamePairsWhateverTheThreadCount) {
  const auto episodes = tinyHomes(3);
  const PolygonMiner miner({});
  const PairSet one = mineDataset(miner, episodes, 1);
  const PairSet two = mineDataset(miner, episodes, 2);
  EXPECT_GT(one.pairs.size(), 0u);
  EXPECT_EQ(one.pairs, two.pairs);
  EXPECT_EQ(formatPairsCsv(one), formatPairsCsv(two));
  EXPECT_EQ(one.method, "polygon");
  EXPECT_EQ(one.extra_column, "overlap_area");
  EXPECT_EQ(one.episodes, (std::vector<std::string>{"home_0001", "home_0002", "home_0003"}));
  for (std::size_t i = 1; i < one.pairs.size(); ++i) {
    const auto& a = one.pairs[i - 1];
    const auto& b = one.pairs[i];
    EXPECT_LT(std::tie(a.episode, a.anchor, a.positive), std::tie(b.episode, b.anchor, b.positive));
  }
}

TEST(MineDataset, VoxelPairsAreTheSameWhateverTheThreadCount) {
  const auto episodes = tinyHomes(2);
  const VoxelMiner miner({});
  const PairSet one = mineDataset(miner, episodes, 1);
  EXPECT_GT(one.pairs.size(), 0u);
  EXPECT_EQ(one.pairs, mineDataset(miner, episodes, 2).pairs);
  EXPECT_EQ(one.extra_column, "shared_voxels");
}

TEST(MineDataset, ReportsProgressForEveryEpisode) {
  const auto episodes = tinyHomes(2);
  std::vector<std::size_t> seen;
  (void)mineDataset(PolygonMiner({}), episodes, 2, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 2u);
    seen.push_back(done);
  });
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<std::size_t>{1, 2}));
}

TEST(MineDataset, RefusesARunWhoseEstimatedMemoryExceedsTheBudgetBeforeMining) {
  const auto episodes = tinyHomes(2);
  const VoxelMiner miner({});
  const double one = miner.estimateBytes(episodes[0]);
  const double two = miner.estimateBytes(episodes[1]);
  ASSERT_GT(one, 0.0);
  MiningRun run;
  std::size_t mined = 0;
  run.progress = [&](std::size_t, std::size_t) { ++mined; };
  // Two threads hold both episodes at once; one thread only the larger.
  run.threads = 2;
  run.max_memory_bytes = 0.99 * (one + two);
  try {
    (void)mineDataset(miner, episodes, run);
    ADD_FAILURE() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "max_memory");
    EXPECT_THAT(e.what(), ::testing::HasSubstr("mining 2 episodes at a time would take about"));
  }
  EXPECT_EQ(mined, 0u);
  run.threads = 1;
  run.max_memory_bytes = 1.01 * std::max(one, two) / 0.7;  // room for the estimate's error
  EXPECT_EQ(mineDataset(miner, episodes, run).pairs.pairs, mineDataset(miner, episodes, 1).pairs);
  // Polygon matching's memory is its pairs': no estimate, no refusal.
  run.max_memory_bytes = 1.0;
  EXPECT_NO_THROW((void)mineDataset(PolygonMiner({}), episodes, run));
}

}  // namespace
}  // namespace voxmatch::mining
