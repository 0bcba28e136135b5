#pragma once
// Reading a dataset to evaluate mined pairs against (`voxmatch evaluate`, `voxmatch compare`).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/io/objects_csv.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::cli {

struct GroundTruthDataset {
  std::vector<Episode> episodes;
  /// objects[i]: episode i's objects.csv, empty when it has none.
  std::vector<std::map<ObjectId, io::ObjectTruth>> objects;
};

/// Reads the dataset and every session's objects.csv where present. Throws DataError naming
/// an episode's detections.csv when it has no object_id column ("no ground truth to `purpose`
/// against"), besides the reading errors of io::readDataset.
[[nodiscard]] GroundTruthDataset readGroundTruthDataset(const std::filesystem::path& dataset,
                                                        const io::ReadOptions& read,
                                                        const std::string& purpose);

}  // namespace voxmatch::cli
