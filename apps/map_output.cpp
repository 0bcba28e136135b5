#include "map_output.hpp"

#include <octomap/OcTree.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <fstream>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/sim/birds_eye.hpp"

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

std::vector<std::uint8_t> renderVoxelMapPng(const Episode& episode,
                                            std::span<const std::size_t> group,
                                            const CarvedMap& map, double voxel_size_m,
                                            const sim::Scene* scene, double pixels_per_m) {
  // Extent: the voxels, the robot's path and the home.
  Eigen::AlignedBox2d extent;
  for (const VoxelIndex& v : map.occupied) extent.extend(voxelCenter(v, voxel_size_m).head<2>());
  for (const Frame& f : episode.frames()) extent.extend(f.world_from_body.translation().head<2>());
  if (scene) extent.extend(scene->bounds);
  if (extent.isEmpty()) extent.extend(Eigen::Vector2d::Zero());
  // Keep the picture within a sane size whatever the extent (8000 px a side).
  const double ppm = std::min(pixels_per_m, 8000.0 / std::max(1.0, extent.sizes().maxCoeff()));
  constexpr int kMargin = 30;
  sim::BirdsEye canvas(extent, ppm, kMargin, 230, 200, {235, 235, 235});
  if (scene) {
    canvas.rooms(*scene, {255, 255, 255});
    for (const sim::Furniture& f : scene->furniture) canvas.fill(f.extent, {215, 215, 215});
  }
  const sim::Bgr path_colour{235, 200, 160};
  {
    std::vector<Eigen::Vector2d> path;
    for (const Frame& f : episode.frames())
      path.push_back(f.world_from_body.translation().head<2>());
    canvas.polyline(path, path_colour);
  }
  const auto bgr = [](const std::array<std::uint8_t, 3>& rgb) {
    return sim::Bgr{rgb[2], rgb[1], rgb[0]};
  };
  // Columns: the first voxel of each (x, y) column in sorted order is its lowest.
  const int cell = std::max(1, static_cast<int>(std::lround(voxel_size_m * ppm)));
  for (std::size_t v = 0; v < map.occupied.size(); ++v) {
    if (v > 0 && map.occupied[v].head<2>() == map.occupied[v - 1].head<2>()) continue;
    const Eigen::Vector3d c = voxelCenter(map.occupied[v], voxel_size_m);
    const auto rgb = groupColor(group[map.occupied_detections[v].front()]);
    const Eigen::Vector2i corner =
        canvas.px(c.head<2>() + Eigen::Vector2d(-0.5, 0.5) * voxel_size_m);
    canvas.rectangle(corner, corner + Eigen::Vector2i(cell - 1, cell - 1), bgr(rgb), -1);
  }
  const sim::Bgr black{0, 0, 0};
  if (scene) {
    for (const sim::SceneObject& o : scene->objects) {
      for (const auto& part : o.parts) canvas.outline(part, black, 1);
    }
    canvas.walls(*scene, {30, 30, 30});
  }
  // Legend and scale bar.
  const int x = canvas.legendX();
  int y = kMargin;
  canvas.text("episode " + episode.id(), {x, y}, black);
  y += 22;
  for (std::size_t g = 0; g < 3; ++g) {
    const int dx = 6 * static_cast<int>(g);
    canvas.rectangle({x + dx, y - 10}, {x + dx + 5, y + 2}, bgr(groupColor(g)), -1);
  }
  canvas.text("occupied voxels by group", {x + 22, y}, black);
  y += 20;
  if (scene) {
    canvas.rectangle({x, y - 10}, {x + 14, y + 2}, black, 1);
    canvas.text("true objects", {x + 22, y}, black);
    y += 20;
  }
  canvas.lineInPixels({x, y - 4}, {x + 14, y - 4}, path_colour, 2);
  canvas.text("robot path (logged)", {x + 22, y}, black);
  y += 30;
  canvas.scaleBar({x, y});
  return canvas.png();
}

void writeVoxelMap(const std::filesystem::path& folder, const Episode& episode,
                   std::span<const Pair> pairs, const CarvedMap& map, octomap::OcTree& tree,
                   double voxel_size_m, const sim::Scene* scene) {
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
  const auto png = renderVoxelMapPng(episode, group, map, voxel_size_m, scene);
  io::writeFileAtomically(folder / "voxels.png",
                          std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace voxmatch::mining
