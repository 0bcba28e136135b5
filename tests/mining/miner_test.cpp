#include "voxmatch/mining/miner.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace voxmatch::mining
