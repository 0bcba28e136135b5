#include "map_output.hpp"

#include <octomap/OcTree.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <opencv2/imgcodecs.hpp>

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
  const EpisodeMining mined = miner.mine(e, {.with_map = true});
  const CarvedMap& map = *mined.map;
  octomap::OcTree& tree = *mined.tree;
  const std::vector<Pair>& pairs = mined.pairs;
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

// A hand-made map: two occupied voxels in one column at (0.5, 0.5) and one at (1.5, 1.0), in
// a 2 × 2 m room with one true object at (1.0, 1.5).
struct SmallMap {
  Episode episode;
  CarvedMap map;
  sim::Scene scene;
  std::vector<std::size_t> group = {0, 1};
  SmallMap() {
    Camera camera;
    camera.width_px = 64;
    camera.height_px = 48;
    camera.K << 32, 0, 32, 0, 32, 24, 0, 0, 1;
    std::vector<Frame> frames{{FrameId(0), 0.0, Eigen::Isometry3d::Identity(), {}}};
    std::vector<Detection> dets(2);
    for (std::size_t d = 0; d < 2; ++d) {
      dets[d].id = DetectionId(static_cast<std::int64_t>(d));
      dets[d].frame_id = FrameId(0);
      dets[d].box_px = {10, 10, 20, 20};
    }
    episode = Episode("small", camera, frames, dets);
    map.occupied = {VoxelIndex(25, 25, 0), VoxelIndex(25, 25, 1), VoxelIndex(75, 50, 0)};
    map.occupied_detections = {{0}, {1}, {1}};
    scene.bounds = Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 2));
    scene.rooms.push_back({0, scene.bounds});
    sim::SceneObject object;
    object.extent.center_xy = {1.0, 1.5};
    object.extent.half_extent = {0.2, 0.1};
    object.parts = {object.extent};
    scene.objects.push_back(object);
  }
};

cv::Vec3b pixelAt(const cv::Mat& image, double x_m, double y_m) {
  // renderVoxelMapPng's layout at 100 px/m: a 30 px margin, the extent's top-left first.
  return image.at<cv::Vec3b>(30 + static_cast<int>(std::lround((2.0 - y_m) * 100)),
                             30 + static_cast<int>(std::lround(x_m * 100)));
}

TEST(MapOutput, TheBirdsEyePictureColoursEachColumnByItsLowestVoxelsGroup) {
  const SmallMap m;
  const auto png = renderVoxelMapPng(m.episode, m.group, m.map, 0.02, &m.scene);
  const cv::Mat image = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 200 + 2 * 30 + 230);  // the room, margins and legend
  EXPECT_EQ(image.rows, 200 + 2 * 30);
  const auto expect_colour = [&](double x, double y, std::size_t g) {
    const auto rgb = groupColor(g);
    const cv::Vec3b p = pixelAt(image, x, y);
    EXPECT_EQ(p[0], rgb[2]) << x << ", " << y;
    EXPECT_EQ(p[1], rgb[1]) << x << ", " << y;
    EXPECT_EQ(p[2], rgb[0]) << x << ", " << y;
  };
  expect_colour(0.51, 0.51, 0);  // voxel centres; the column's lowest voxel belongs to detection 0
  expect_colour(1.51, 1.01, 1);
  EXPECT_EQ(pixelAt(image, 1.0, 1.0), cv::Vec3b(255, 255, 255));  // the empty room
  const cv::Vec3b outline = pixelAt(image, 0.8, 1.5);  // the object's (anti-aliased) outline
  EXPECT_LT(std::max({outline[0], outline[1], outline[2]}), 100);
  // Without a scene the picture spans the voxels and the path only, and still decodes.
  const cv::Mat bare =
      cv::imdecode(renderVoxelMapPng(m.episode, m.group, m.map, 0.02, nullptr), cv::IMREAD_COLOR);
  ASSERT_FALSE(bare.empty());
  EXPECT_LT(bare.rows, image.rows);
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
  EXPECT_FALSE(cv::imread((dir / "voxels.png").string()).empty());
}

}  // namespace
}  // namespace voxmatch::mining
