#pragma once
// Where the precision goes: the wrong pairs of a run, each put into the first of these causes
// that fits it, from the ground truth alone (object ids, objects.csv, the logged poses).
//
//   false_positive    a detection of no real object (object_id −1);
//   unlocated         an object with no place in objects.csv (on KITTI without --static-only,
//                     and for tracks --static-only drops: moving objects), or no objects.csv;
//   same_place        the two objects' centres lie within same_place_m of each other
//                     horizontally: one physical object with two ids (a KITTI track split in
//                     two, a label artefact) or objects stacked on one another;
//   depth_ambiguity   one object's centre projects into the other detection's box (in front
//                     of its camera, within max_depth_m): two objects along the same rays, one
//                     behind the other, which a frustum cannot tell apart;
//   other             none of these: the frusta meet away from both objects' centres, through
//                     pose or calibration error, an object's extent or the miner's bounds.

#include <map>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/io/objects_csv.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace voxmatch::eval {

struct ExplainOptions {
  /// Centres closer than this (horizontal, m) are one place (same_place).
  double same_place_m = 0.5;
  /// How far a camera sees an object whose centre projects into its box (depth_ambiguity).
  double max_depth_m = 0.7;
  /// Throws OptionError naming the field: same_place_m or max_depth_m not in (0, 100].
  void validate() const;
};

struct FalsePairCause {
  std::string cause;      ///< one of the names above
  std::size_t pairs = 0;  ///< wrong pairs put here
  double share = 0.0;     ///< … over all wrong pairs (0 when there are none)
};

struct FalsePairBreakdown {
  std::size_t pairs = 0;        ///< mined pairs
  std::size_t wrong_pairs = 0;  ///< of which wrong
  /// Every cause, in the order above, including those with no pairs.
  std::vector<FalsePairCause> causes;
};

/// Classifies every wrong pair of `pairs` (normalised, Pair::episode indexing `episodes`);
/// `objects[i]` is episode i's objects.csv, empty when it has none. Throws
/// std::invalid_argument when an episode has no ground truth or a pair names an unknown
/// detection. Validates the options.
[[nodiscard]] FalsePairBreakdown explainFalsePairs(
    std::span<const Episode> episodes, const mining::PairSet& pairs,
    std::span<const std::map<ObjectId, io::ObjectTruth>> objects, const ExplainOptions& options);

/// The breakdown of the union of disjoint parts of a dataset from the parts' breakdowns (as
/// explainFalsePairs returns them): counts added, shares over the total. Throws
/// std::invalid_argument when the parts' causes differ.
[[nodiscard]] FalsePairBreakdown combineBreakdowns(std::span<const FalsePairBreakdown> parts);

}  // namespace voxmatch::eval
