#include "map_output.hpp"

#include <octomap/OcTree.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "test_util.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::mining {
namespace {

using test::TempDir;

TEST(MapOutput, GroupColoursCycleThroughTwentyDistinctOnes) {
  for (std::size_t i = 0; i < 20; ++i) {
    for (std::size_t j = i + 1; j < 20; ++j) EXPECT_NE(groupColor(i), groupColor(j));
  }
  EXPECT_EQ(groupColor(3), groupColor(23));
}

TEST(MapOutput, WritesTheOctoMapAndAColouredPointCloudOfTheOccupiedVoxels) {
  TempDir dir;
  const Episode e = sim::simulateHome(sim::SimulatorOptions::preset(sim::Preset::kTiny), 0).episode;
  const VoxelMiner miner({});
  CarvedMap map;
  octomap::OcTree tree(0.02);
  const auto pairs = miner.mineEpisode(e, &map, &tree);
  ASSERT_FALSE(map.occupied.empty());
  writeVoxelMap(dir.path(), e, pairs, map, tree, 0.02);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  ASSERT_EQ(pcl::io::loadPLYFile((dir / "voxels.ply").string(), cloud), 0);
  ASSERT_EQ(cloud.size(), map.occupied.size());
  const Eigen::Vector3d c = voxelCenter(map.occupied.front(), 0.02);
  EXPECT_NEAR(cloud[0].x, c.x(), 1e-6);
  EXPECT_NEAR(cloud[0].z, c.z(), 1e-6);
  const auto groups = groupDetections(e, pairs);
  const auto colour = groupColor(groups[map.occupied_detections.front().front()]);
  EXPECT_EQ(cloud[0].r, colour[0]);
  EXPECT_EQ(cloud[0].b, colour[2]);
  octomap::OcTree back(0.02);
  ASSERT_TRUE(back.readBinary((dir / "map.bt").string()));
  const auto* node = back.search(c.x(), c.y(), c.z());
  ASSERT_NE(node, nullptr);
  EXPECT_TRUE(back.isNodeOccupied(node));
}

TEST(MapOutput, AnEmptyMapIsAValidEmptyCloud) {
  TempDir dir;
  const Episode e = sim::simulateHome(sim::SimulatorOptions::preset(sim::Preset::kTiny), 0).episode;
  CarvedMap empty;
  octomap::OcTree tree(0.02);
  writeVoxelMap(dir.path(), e, {}, empty, tree, 0.02);
  EXPECT_THAT(test::readText(dir / "voxels.ply"), ::testing::HasSubstr("element vertex 0\n"));
  octomap::OcTree back(0.02);
  EXPECT_TRUE(back.readBinary((dir / "map.bt").string()));
}

}  // namespace
}  // namespace voxmatch::mining
