#pragma once
// Map outputs of the voxel miner, per episode (part of the CLI, which links PCL; the library
// does not, so that projects using it need not find PCL):
//  - map.bt: the fused octomap::OcTree in OctoMap's binary format (opens in octovis);
//  - voxels.ply: the occupied voxels' centres as a binary PLY point cloud (PCL), coloured by
//    the group of the first detection that covers each voxel (groups as in groups.csv);
//  - voxels.png: a bird's-eye picture (OpenCV) of the occupied voxels' columns in the same
//    colours, over the robot's logged path and, for simulated homes (scene.json), the rooms,
//    walls, furniture and the true objects' outlines.

#include <filesystem>
#include <span>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/mining/pair_set.hpp"
#include "voxmatch/mining/voxel_miner.hpp"
#include "voxmatch/sim/scene.hpp"

namespace voxmatch::mining {

/// Colour (r, g, b) of group `g` in map outputs: a fixed 20-colour palette, cycled.
[[nodiscard]] std::array<std::uint8_t, 3> groupColor(std::size_t g);

/// PNG bytes of the bird's-eye picture: each occupied (x, y) column filled in the colour of
/// the group of its lowest voxel's first detection, at `pixels_per_m`, north up. `scene`
/// (may be null) adds the home and the true objects (outlined in black).
[[nodiscard]] std::vector<std::uint8_t> renderVoxelMapPng(const Episode& episode,
                                                          std::span<const std::size_t> group,
                                                          const CarvedMap& map, double voxel_size_m,
                                                          const sim::Scene* scene,
                                                          double pixels_per_m = 100.0);

/// Writes map.bt, voxels.ply and voxels.png into `folder` (which must exist); writing map.bt
/// turns the tree into its maximum-likelihood form. `scene` may be null. Throws DataError when
/// a file cannot be written.
void writeVoxelMap(const std::filesystem::path& folder, const Episode& episode,
                   std::span<const Pair> pairs, const CarvedMap& map, octomap::OcTree& tree,
                   double voxel_size_m, const sim::Scene* scene = nullptr);

}  // namespace voxmatch::mining
