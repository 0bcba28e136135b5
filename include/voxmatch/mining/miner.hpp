#pragma once
// The interface every miner implements, and running one over a dataset.

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace voxmatch::mining {

class Miner {
 public:
  virtual ~Miner() = default;
  /// "polygon", "voxel": the `method` column of pairs.csv.
  [[nodiscard]] virtual std::string name() const = 0;
  /// Name of Pair::extra in pairs.csv.
  [[nodiscard]] virtual std::string extraColumn() const = 0;
  /// Pairs of one episode (Pair::episode is left 0; any order). Must be thread-safe: episodes
  /// are mined concurrently.
  [[nodiscard]] virtual std::vector<Pair> mineEpisode(const Episode& episode) const = 0;
};

/// Mines every episode (in parallel with TBB; `threads` ≤ 0 uses every core) and returns the
/// normalised PairSet — the same whatever the thread count. `progress` (may be empty) is
/// called with (episodes done, total), serialised.
[[nodiscard]] PairSet mineDataset(
    const Miner& miner, std::span<const Episode> episodes, int threads = 0,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace voxmatch::mining
