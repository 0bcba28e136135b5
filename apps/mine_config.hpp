#pragma once
// The YAML configuration of `voxmatch mine` (also read by `voxmatch calibrate`): `method:` and
// the miners' options by their library names, at the top level or under `polygon:` / `voxel:`.

#include <filesystem>
#include <string>

#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"

namespace voxmatch::cli {

/// Applies the file's settings to `method` and the option structs. Throws DataError naming
/// the file and line of an unknown key, a value of the wrong type or a section that is not a
/// map.
void readConfig(const std::filesystem::path& file, std::string& method,
                mining::PolygonMinerOptions& polygon, mining::VoxelMinerOptions& voxel);

}  // namespace voxmatch::cli
