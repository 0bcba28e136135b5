#pragma once
// The stages of VoxelMiner::mine (voxel_miner.hpp), exposed for benchmarks and tools; not part
// of the stable API.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/mining/frustum.hpp"
#include "voxmatch/mining/voxel_miner.hpp"

namespace octomap {
class OcTree;
}

namespace voxmatch::mining {

/// The incidence matrix A of an episode in CSR form: voxels (their octomap::OcTreeKey, the
/// three 16-bit words packed into 48 bits, x most significant; ascending) and,
/// for each, the detections (indices into episode.detections(), ascending) whose bounded
/// frusta contain its centre.
struct VoxelIncidences {
  std::vector<std::uint64_t> voxels;
  std::vector<std::uint32_t> start;      ///< voxels.size() + 1 offsets into `detection`
  std::vector<std::uint32_t> detection;  ///< one entry per incidence
  std::vector<std::uint32_t> frame_of;   ///< frame index of each detection
  std::vector<bool> pairable;            ///< voxel attributed by ≥ 2 frames
  [[nodiscard]] VoxelIndex voxel(std::size_t v) const;
};

/// Throws DataError(episode id) when a detection's camera lies so far from the world origin that
/// its frustum would leave OctoMap's key range (2¹⁵ voxels either way).
void checkWorldExtent(const Episode& episode, const VoxelMinerOptions& options);

/// An estimate of how many incidences enumerateIncidences finds, before finding them: the
/// frusta of up to 32 evenly spaced detections counted on a grid no finer than max_depth/64,
/// scaled by the volume ratio to the voxel size and by the detection count. Throws as
/// checkWorldExtent.
[[nodiscard]] double estimateIncidences(const Episode& episode, const VoxelMinerOptions& options);

/// Stage 1: every detection's bounded frustum enumerated (frustum.hpp). Throws DataError as
/// checkWorldExtent; OptionError("max_memory") before storing more than `max_incidences`;
/// OptionError when a voxel falls outside OctoMap's key range or the episode exceeds 2³²
/// incidences.
[[nodiscard]] VoxelIncidences enumerateIncidences(
    const Episode& episode, const VoxelMinerOptions& options,
    std::uint64_t max_incidences = std::numeric_limits<std::uint64_t>::max());
/// Stage 2: misses per voxel — the frames that see a pairable voxel (field of view, depth
/// bounds) with none of their bounded frusta containing it. All zero when carving is off.
[[nodiscard]] std::vector<std::uint32_t> carveMisses(const Episode& episode,
                                                     const VoxelIncidences& incidences,
                                                     const VoxelMinerOptions& options);
/// Stage 3: one log-odds update per voxel (hits · logit(prob_hit) + misses · logit(prob_miss))
/// into `tree`, configured with the options' sensor model; returns which voxels are occupied.
[[nodiscard]] std::vector<bool> fuseIntoOctree(const VoxelIncidences& incidences,
                                               std::span<const std::uint32_t> misses,
                                               const VoxelMinerOptions& options,
                                               octomap::OcTree& tree);
/// Stage 3 without the tree: the same occupancy as fuseIntoOctree (OctoMap's float log-odds
/// from 0, clamped, against the threshold), for runs that write no map.
[[nodiscard]] std::vector<bool> occupiedVoxels(const VoxelIncidences& incidences,
                                               std::span<const std::uint32_t> misses,
                                               const VoxelMinerOptions& options);
/// Stage 4: shared voxels (AᵀA over occupied voxels) and scores; pairs sorted by
/// (anchor, positive). With `track_of` (the track of each detection, trackDetections) not
/// empty: incidences the track does not support (VoxelMinerOptions::track_support) are
/// dropped first, pairs within a track score 1 and pairs across tracks are scored by voxels.
[[nodiscard]] std::vector<Pair> scoreVoxelPairs(const Episode& episode,
                                                const VoxelIncidences& incidences,
                                                const std::vector<bool>& occupied,
                                                const VoxelMinerOptions& options,
                                                std::span<const std::uint32_t> track_of = {});

}  // namespace voxmatch::mining
