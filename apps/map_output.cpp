#include "map_output.hpp"

#include <octomap/OcTree.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <fstream>

#include "voxmatch/core/error.hpp"

namespace voxmatch::mining {

std::array<std::uint8_t, 3> groupColor(std::size_t g) {
  // The "tab20" palette.
  static constexpr std::array<std::array<std::uint8_t, 3>, 20> kPalette = {{
      {31, 119, 180},  {174, 199, 232}, {255, 127, 14},  {255, 187, 120}, {44, 160, 44},
      {152, 223, 138}, {214, 39, 40},   {255, 152, 150}, {148, 103, 189}, {197, 176, 213},
      {140, 86, 75},   {196, 156, 148}, {227, 119, 194}, {247, 182, 210}, {127, 127, 127},
      {199, 199, 199}, {188, 189, 34},  {219, 219, 141}, {23, 190, 207},  {158, 218, 229},
  }};
  return kPalette[g % kPalette.size()];
}

void writeVoxelMap(const std::filesystem::path& folder, const Episode& episode,
                   std::span<const Pair> pairs, const CarvedMap& map, octomap::OcTree& tree,
                   double voxel_size_m) {
  const auto bt = folder / "map.bt";
  {
    // OctoMap's binary format, written here with the header writeBinary() writes: Debian's
    // liboctomap prints progress to stderr from writeBinary(), while writeBinaryData() is
    // compiled in this file.
    std::ofstream out(bt, std::ios::binary);
    tree.toMaxLikelihood();
    tree.prune();
    out << "# Octomap OcTree binary file\n# written by voxmatch mine --method voxel\n#\n"
        << "id " << tree.getTreeType() << "\nsize " << tree.size() << "\nres "
        << tree.getResolution() << "\ndata\n";
    tree.writeBinaryData(out);
    if (!out.flush()) throw DataError(bt, 0, "cannot write OctoMap file");
  }
  const auto group = groupDetections(episode, pairs);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.reserve(map.occupied.size());
  for (std::size_t v = 0; v < map.occupied.size(); ++v) {
    const Eigen::Vector3d c = voxelCenter(map.occupied[v], voxel_size_m);
    const auto colour = groupColor(group[map.occupied_detections[v].front()]);
    pcl::PointXYZRGB p(colour[0], colour[1], colour[2]);
    p.x = static_cast<float>(c.x());
    p.y = static_cast<float>(c.y());
    p.z = static_cast<float>(c.z());
    cloud.push_back(p);
  }
  const auto ply = folder / "voxels.ply";
  if (cloud.empty() || pcl::io::savePLYFileBinary(ply.string(), cloud) != 0) {
    if (!cloud.empty()) throw DataError(ply, 0, "cannot write PLY file");
    // PCL refuses empty clouds: write a valid PLY with no vertices.
    std::ofstream out(ply, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
           "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
           "property uchar blue\nend_header\n";
    if (!out) throw DataError(ply, 0, "cannot write PLY file");
  }
}

}  // namespace voxmatch::mining
