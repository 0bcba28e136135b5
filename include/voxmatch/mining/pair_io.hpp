#pragma once
// Mining outputs (all three written by every miner):
//  - pairs.csv: episode,anchor,positive,anchor_frame,positive_frame,score,method,<extra>
//    one row per pair (anchor < positive), <extra> the method's own column (overlap_area for
//    polygon matching, shared_voxels for the voxel miner);
//  - positives.jsonl: one JSON object per detection, in dataset order:
//    {"episode", "detection", "frame", "image", "box": [x_min, y_min, x_max, y_max],
//     "label", "positives": [{"detection", "frame", "image", "box", "score"}, …]}
//    (image is null when the frame has none; positives by descending score, then id);
//  - groups.csv: episode,detection,group — every detection, groups numbered per episode.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace voxmatch::mining {

[[nodiscard]] std::string formatPairsCsv(const PairSet& set);
[[nodiscard]] std::string formatGroupsCsv(std::span<const Episode> episodes, const PairSet& set);
[[nodiscard]] std::string formatPositivesJsonl(std::span<const Episode> episodes,
                                               const PairSet& set);

/// Writes pairs.csv, positives.jsonl and groups.csv into an existing folder.
void writeMiningFiles(const std::filesystem::path& folder, std::span<const Episode> episodes,
                      const PairSet& set);

/// Writes pairs.csv, positives.jsonl and groups.csv into `folder`, built under a temporary
/// name and renamed into place. Throws DataError when the folder exists and
/// `replace_existing` is false.
void writeMiningOutputs(const std::filesystem::path& folder, std::span<const Episode> episodes,
                        const PairSet& set, bool replace_existing);

/// A pairs.csv read back, matched against a dataset: Pair::episode indexes `episodes`.
/// Throws DataError(file, line, …) for a missing column, a malformed number, an unknown
/// episode, detection or frame, a frame that is not the detection's, a pair of one frame,
/// a score outside [0, 1], mixed methods, or a duplicate pair.
[[nodiscard]] PairSet readPairsCsv(const std::filesystem::path& file,
                                   std::span<const Episode> episodes);

}  // namespace voxmatch::mining
