#pragma once
// Mined pairs and the groups they induce.
//
// A pair links two detections of different frames of one episode (a proposed "same physical
// object"); a positive of a detection is the other side of one of its pairs; a group is a
// connected set of detections under the pairs.

#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"

namespace voxmatch::mining {

struct Pair {
  std::size_t episode = 0;  ///< index into the dataset's episodes
  DetectionId anchor;       ///< the smaller detection id of the two
  DetectionId positive;
  FrameId anchor_frame;
  FrameId positive_frame;
  double score = 0.0;  ///< method-specific, higher is more confident, in [0, 1]
  double extra = 0.0;  ///< the method's own figure (PairSet::extra_column)

  bool operator==(const Pair&) const = default;
};

/// Pairs of a dataset in deterministic order: by episode, anchor, positive.
struct PairSet {
  std::string method;                 ///< "polygon", "voxel", …
  std::string extra_column;           ///< name of Pair::extra in pairs.csv ("overlap_area", …)
  std::vector<std::string> episodes;  ///< episode ids, indexed by Pair::episode
  std::vector<Pair> pairs;

  /// Puts anchor < positive in every pair and sorts. Throws std::invalid_argument when a
  /// pair links a detection to itself or appears twice.
  void normalize();
};

/// Groups of one episode: union-find over its pairs. group[i] is the group of
/// episode.detections()[i]; groups are numbered 0, 1, … in order of their first detection,
/// and a detection without pairs forms a group of its own. Throws std::invalid_argument when
/// a pair names a detection the episode does not have.
[[nodiscard]] std::vector<std::size_t> groupDetections(const Episode& episode,
                                                       std::span<const Pair> pairs);

/// The pairs of episode `index` (a contiguous range of a normalised PairSet).
[[nodiscard]] std::span<const Pair> pairsOfEpisode(const PairSet& set, std::size_t index);

}  // namespace voxmatch::mining
