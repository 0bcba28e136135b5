#pragma once
// The options of `voxmatch mine` as one value: which miner, and each miner's options, with
// their table (io/option_schema.hpp) for configuration files, flags and the run manifest.
//
// The manifest, run.yaml, is written beside every mining output. It is itself a valid mining
// configuration — `method:` and, under a section named after the method, every option of that
// miner with the value used — so that it records what produced the output and reproduces it
// (`voxmatch mine DATASET --config run.yaml`), and `voxmatch evaluate` reads the max depth
// from it.

#include <filesystem>
#include <memory>
#include <string>

#include "voxmatch/io/option_schema.hpp"
#include "voxmatch/mining/miner.hpp"
#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"

namespace voxmatch::mining {

struct MiningOptions {
  std::string method = "polygon";  ///< "polygon" (the paper's baseline) or "voxel"
  PolygonMinerOptions polygon;
  VoxelMinerOptions voxel;

  /// Throws OptionError for a method other than polygon or voxel, or the chosen miner's
  /// options' error (PolygonMinerOptions::validate, VoxelMinerOptions::validate).
  void validate() const;
  /// The chosen miner's max_depth_m.
  [[nodiscard]] double maxDepth() const;
  /// The chosen miner (validates).
  [[nodiscard]] std::unique_ptr<Miner> makeMiner() const;
};

/// Every option of `options`, bound to it: `method` at the top level only, the polygon
/// miner's options in section "polygon" and the voxel miner's in "voxel" (a key both have,
/// such as max_depth_m, sets both from the top level).
[[nodiscard]] io::OptionTable miningOptionTable(MiningOptions& options);

/// The text of run.yaml for a run with `options` (see the top of this file).
[[nodiscard]] std::string miningManifest(const MiningOptions& options);

/// The options a run.yaml records; throws DataError as OptionTable::readYaml.
[[nodiscard]] MiningOptions readMiningManifest(const std::filesystem::path& file);

}  // namespace voxmatch::mining
