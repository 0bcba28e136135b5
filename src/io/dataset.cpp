#include "voxmatch/io/dataset.hpp"

#include "voxmatch/core/error.hpp"

namespace voxmatch::io {

void Dataset::requireGroundTruth(const std::string& purpose) const {
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    if (!episodes[i].hasGroundTruth()) {
      throw DataError(sessions[i].folder / "detections.csv", 1,
                      "no ground truth to " + purpose + " against", "object_id column missing");
    }
  }
}

std::map<ObjectId, ObjectTruth> readSessionObjects(const std::filesystem::path& folder,
                                                   const Episode& episode) {
  const auto file = folder / "objects.csv";
  if (!std::filesystem::exists(file)) return {};
  std::map<ObjectId, ObjectTruth> objects = readObjectsCsv(file);
  // Every object a detection shows must be listed, or figures that need the objects
  // (reachable pairs, view angles) would silently leave its pairs out.
  for (const Detection& det : episode.detections()) {
    if (!det.object_id || det.object_id->value() < 0) continue;
    if (objects.count(*det.object_id) == 0) {
      throw DataError(file, 0,
                      "object_id " + std::to_string(det.object_id->value()) + " of detection " +
                          std::to_string(det.id.value()) + " is not listed");
    }
  }
  return objects;
}

Dataset loadDataset(const std::filesystem::path& path, const ReadOptions& options,
                    Objects objects) {
  Dataset d;
  d.episodes = readDataset(path, options, &d.sessions);
  d.objects.resize(d.episodes.size());
  if (objects == Objects::kRead) {
    for (std::size_t i = 0; i < d.episodes.size(); ++i) {
      d.objects[i] = readSessionObjects(d.sessions[i].folder, d.episodes[i]);
    }
  }
  return d;
}

}  // namespace voxmatch::io
