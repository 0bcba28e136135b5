#pragma once
// A dataset as the commands use it: its episodes, where each came from, and, for evaluation,
// each session's objects.csv.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/io/objects_csv.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::io {

struct Dataset {
  std::vector<Episode> episodes;
  std::vector<SessionReport> sessions;  ///< one per episode, in the same order
  /// objects[i]: episode i's objects.csv (read with Objects::kRead), empty when it has none.
  std::vector<std::map<ObjectId, ObjectTruth>> objects;

  /// Throws DataError naming the detections.csv (line 1) of the first episode without an
  /// object_id column: "no ground truth to <purpose> against".
  void requireGroundTruth(const std::string& purpose) const;
};

/// The objects.csv of a session folder read for `episode` (read from that folder), or an
/// empty map when there is none. Throws DataError as readObjectsCsv does, and for an
/// objects.csv that leaves out an object a detection shows.
[[nodiscard]] std::map<ObjectId, ObjectTruth> readSessionObjects(
    const std::filesystem::path& folder, const Episode& episode);

/// Whether loadDataset reads each session's objects.csv.
enum class Objects { kSkip, kRead };

/// Reads the dataset (readDataset: one session folder, or a folder of session folders) and,
/// with Objects::kRead, every session's objects.csv where present. Throws DataError as
/// readDataset and readObjectsCsv do, and for an objects.csv that leaves out an object a
/// detection shows.
[[nodiscard]] Dataset loadDataset(const std::filesystem::path& path,
                                  const ReadOptions& options = {},
                                  Objects objects = Objects::kSkip);

}  // namespace voxmatch::io
