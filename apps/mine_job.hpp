#pragma once
// Mining a dataset into an output folder: what `voxmatch mine` does, also run by `voxmatch
// compare` for each of its runs.

#include <filesystem>
#include <optional>
#include <string>

#include "voxmatch/io/session.hpp"
#include "voxmatch/mining/mining_options.hpp"

namespace voxmatch::cli {

struct MineJob {
  std::string dataset;  ///< session folder, or folder of session folders
  std::filesystem::path out;
  mining::MiningOptions options;
  bool maps = true;               ///< voxel: maps/EPISODE/map.bt, voxels.ply, voxels.png
  int threads = 0;                ///< 0: every core
  double max_memory_bytes = 0.0;  ///< MiningRun::max_memory_bytes (0: no bound)
  bool force = false;             ///< replace an existing `out`
  io::ReadOptions read;
  bool progress = false;  ///< episodes mined, on stderr (a bar on a terminal, else a summary)
  /// Where the crops are (CROP_ROOT/EPISODE/crops/ID.png, as `voxmatch crops` writes them);
  /// default: each session folder's own crops/ (simulate --appearance).
  std::optional<std::filesystem::path> crops;
  /// The folder the summary names, when `out` is a staging folder renamed later (default:
  /// `out`).
  std::optional<std::filesystem::path> report_as;
};

/// Reads the dataset, mines it and writes `out` (pairs.csv, positives.jsonl, groups.csv,
/// run.yaml and, for the voxel miner with maps, maps/) all or nothing; returns the summary
/// `voxmatch mine` prints. Throws OptionError and DataError as the miners and readers do, and
/// OptionError("--threads") for a negative thread count.
[[nodiscard]] std::string mineToFolder(const MineJob& job);

}  // namespace voxmatch::cli
