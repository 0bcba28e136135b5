#include "map_output.hpp"

#include <octomap/OcTree.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"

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
  constexpr int kLegend = 230;
  const int w = static_cast<int>(std::ceil(extent.sizes().x() * ppm)) + 2 * kMargin + kLegend;
  const int h = std::max(static_cast<int>(std::ceil(extent.sizes().y() * ppm)) + 2 * kMargin, 200);
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(235, 235, 235));
  const auto px = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d rel = p - extent.min();
    return cv::Point(kMargin + static_cast<int>(std::lround(rel.x() * ppm)),
                     kMargin + static_cast<int>(std::lround((extent.sizes().y() - rel.y()) * ppm)));
  };
  const auto polygon = [&](const sim::OrientedBox& b) {
    std::vector<cv::Point> pts;
    for (const auto& c : b.footprint()) pts.push_back(px(c));
    return pts;
  };
  if (scene) {
    for (const sim::Room& r : scene->rooms) {
      cv::rectangle(image, px({r.bounds.min().x(), r.bounds.max().y()}),
                    px({r.bounds.max().x(), r.bounds.min().y()}), cv::Scalar(255, 255, 255),
                    cv::FILLED);
    }
    for (const sim::Furniture& f : scene->furniture) {
      cv::fillConvexPoly(image, polygon(f.extent), cv::Scalar(215, 215, 215), cv::LINE_AA);
    }
  }
  {
    std::vector<cv::Point> path;
    for (const Frame& f : episode.frames())
      path.push_back(px(f.world_from_body.translation().head<2>()));
    cv::polylines(image, std::vector<std::vector<cv::Point>>{path}, false,
                  cv::Scalar(235, 200, 160), 1, cv::LINE_AA);
  }
  // Columns: the first voxel of each (x, y) column in sorted order is its lowest.
  const int cell = std::max(1, static_cast<int>(std::lround(voxel_size_m * ppm)));
  for (std::size_t v = 0; v < map.occupied.size(); ++v) {
    if (v > 0 && map.occupied[v].head<2>() == map.occupied[v - 1].head<2>()) continue;
    const Eigen::Vector3d c = voxelCenter(map.occupied[v], voxel_size_m);
    const auto rgb = groupColor(group[map.occupied_detections[v].front()]);
    const cv::Point corner = px(c.head<2>() + Eigen::Vector2d(-0.5, 0.5) * voxel_size_m);
    cv::rectangle(image, corner, corner + cv::Point(cell - 1, cell - 1),
                  cv::Scalar(rgb[2], rgb[1], rgb[0]), cv::FILLED);
  }
  if (scene) {
    for (const sim::SceneObject& o : scene->objects) {
      for (const auto& part : o.parts) {
        cv::polylines(image, std::vector<std::vector<cv::Point>>{polygon(part)}, true,
                      cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
    }
    const int wall_px = std::max(2, static_cast<int>(std::lround(0.1 * ppm)));
    for (const sim::Wall& wall : scene->walls) {
      cv::line(image, px(wall.a), px(wall.b), cv::Scalar(30, 30, 30), wall_px);
    }
  }
  // Legend and scale bar.
  const int x = w - kLegend + 10;
  int y = kMargin;
  const auto text = [&](const std::string& s, cv::Point at) {
    cv::putText(image, s, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  text("episode " + episode.id(), {x, y});
  y += 22;
  for (std::size_t g = 0; g < 3; ++g) {
    const auto rgb = groupColor(g);
    cv::rectangle(image, {x + 6 * static_cast<int>(g), y - 10},
                  {x + 6 * static_cast<int>(g) + 5, y + 2}, cv::Scalar(rgb[2], rgb[1], rgb[0]),
                  cv::FILLED);
  }
  text("occupied voxels by group", {x + 22, y});
  y += 20;
  if (scene) {
    cv::rectangle(image, {x, y - 10}, {x + 14, y + 2}, cv::Scalar(0, 0, 0), 1);
    text("true objects", {x + 22, y});
    y += 20;
  }
  cv::line(image, {x, y - 4}, {x + 14, y - 4}, cv::Scalar(235, 200, 160), 2);
  text("robot path (logged)", {x + 22, y});
  y += 30;
  const int bar = static_cast<int>(std::lround(ppm));
  cv::line(image, {x, y}, {x + bar, y}, cv::Scalar(0, 0, 0), 2);
  text("1 m", {x + bar + 6, y + 4});
  std::vector<std::uint8_t> png;
  cv::imencode(".png", image, png);
  return png;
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
