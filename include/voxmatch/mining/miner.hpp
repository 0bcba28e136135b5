#pragma once
// The interface every miner implements, and running one over a dataset.

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/io/option_schema.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace octomap {
class OcTree;
}

namespace voxmatch::mining {

struct CarvedMap;  // voxel_miner.hpp

/// The admissible max depths (horizontal distance from the camera, m) of every miner and of
/// the evaluation: (0, 100].
inline const io::OptionRange kMaxDepthRange{0.0, 100.0, true, false};

/// The work mining did (the voxel miner's counts; zero for miners without voxels).
struct MiningStatistics {
  std::size_t incidences = 0;     ///< (voxel, detection) pairs enumerated
  std::size_t voxels = 0;         ///< distinct voxels hit
  std::size_t carved_voxels = 0;  ///< voxels carved or at or below the occupancy threshold
  MiningStatistics& operator+=(const MiningStatistics& other);
};

/// What a caller wants beside the pairs.
struct MineRequest {
  bool with_map = false;  ///< the carved map and the fused tree (miners that build one)
  /// The memory mining the episode may take (bytes; 0: no bound). A miner whose work grows
  /// with its options (the voxel miner) throws OptionError("max_memory") before exceeding it.
  double max_bytes = 0.0;
};

/// What mining one episode gave.
struct EpisodeMining {
  std::vector<Pair> pairs;  ///< Pair::episode left 0; any order
  MiningStatistics statistics;
  /// With MineRequest::with_map, from a miner that builds them (the voxel miner): the
  /// surviving voxels and their detections, and the fused OctoMap; else null.
  std::shared_ptr<CarvedMap> map;
  std::shared_ptr<octomap::OcTree> tree;
};

class Miner {
 public:
  virtual ~Miner() = default;
  /// "polygon", "voxel": the `method` column of pairs.csv.
  [[nodiscard]] virtual std::string name() const = 0;
  /// Name of Pair::extra in pairs.csv.
  [[nodiscard]] virtual std::string extraColumn() const = 0;
  /// Mines one episode. Must be thread-safe and keep no state: episodes are mined
  /// concurrently, and the result depends on the episode and the options alone.
  [[nodiscard]] virtual EpisodeMining mine(const Episode& episode,
                                           const MineRequest& request) const = 0;

  /// An estimate, made quickly before mining, of the peak memory (bytes) mine() takes on
  /// `episode` beyond the episode itself; 0 for miners whose memory is that of their pairs.
  [[nodiscard]] virtual double estimateBytes(const Episode& /*episode*/) const { return 0.0; }
  /// The pairs of one episode (mine() without a map).
  [[nodiscard]] std::vector<Pair> mineEpisode(const Episode& episode) const {
    return mine(episode, {}).pairs;
  }
};

/// What mining a dataset gave.
struct DatasetMining {
  PairSet pairs;                ///< normalised: the same whatever the thread count
  MiningStatistics statistics;  ///< summed over the episodes
};

/// How to mine a dataset.
struct MiningRun {
  int threads = 0;  ///< ≤ 0: every core
  /// The memory the episodes in flight may take together (bytes; 0: no bound). Before any
  /// mining, the estimates (Miner::estimateBytes) of the largest episodes that can be in
  /// flight at once are checked against it; each worker then mines within its share.
  double max_memory_bytes = 0.0;
  /// Called (may be empty) with (episodes done, total), serialised.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// Mines every episode in parallel (TBB). Throws OptionError("max_memory"), before mining,
/// when the estimated memory exceeds run.max_memory_bytes, saying what would be needed.
[[nodiscard]] DatasetMining mineDataset(const Miner& miner, std::span<const Episode> episodes,
                                        const MiningRun& run);

/// For streaming runs, which see one episode at a time: the share of `budget_bytes` (> 0) that
/// each of `at_once` episodes mined together may take (passed on as MineRequest::max_bytes).
/// Throws OptionError("max_memory") when Miner::estimateBytes(episode) exceeds it, saying what
/// would be needed. Returns 0, checking nothing, when the budget is 0 (no bound).
double checkEpisodeBudget(const Miner& miner, const Episode& episode, double budget_bytes,
                          std::size_t at_once);

/// The pairs alone: mineDataset(miner, episodes, {threads, {}, progress}).pairs.
[[nodiscard]] PairSet mineDataset(
    const Miner& miner, std::span<const Episode> episodes, int threads = 0,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace voxmatch::mining
