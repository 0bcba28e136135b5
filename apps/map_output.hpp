#pragma once
// Map outputs of the voxel miner, per episode (part of the CLI, which links PCL; the library
// does not, so that projects using it need not find PCL):
//  - map.bt: the fused octomap::OcTree in OctoMap's binary format (opens in octovis);
//  - voxels.ply: the occupied voxels' centres as a binary PLY point cloud (PCL), coloured by
//    the group of the first detection that covers each voxel (groups as in groups.csv).

#include <filesystem>
#include <span>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/mining/pair_set.hpp"
#include "voxmatch/mining/voxel_miner.hpp"

namespace voxmatch::mining {

/// Colour (r, g, b) of group `g` in map outputs: a fixed 20-colour palette, cycled.
[[nodiscard]] std::array<std::uint8_t, 3> groupColor(std::size_t g);

/// Writes map.bt and voxels.ply into `folder` (which must exist); writing map.bt turns the
/// tree into its maximum-likelihood form. Throws DataError when a file cannot be written.
void writeVoxelMap(const std::filesystem::path& folder, const Episode& episode,
                   std::span<const Pair> pairs, const CarvedMap& map, octomap::OcTree& tree,
                   double voxel_size_m);

}  // namespace voxmatch::mining
