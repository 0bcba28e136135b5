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

Dataset loadDataset(const std::filesystem::path& path, const ReadOptions& options,
                    Objects objects) {
  Dataset d;
  d.episodes = readDataset(path, options, &d.sessions);
  d.objects.resize(d.episodes.size());
  if (objects == Objects::kRead) {
    for (std::size_t i = 0; i < d.episodes.size(); ++i) {
      const auto file = d.sessions[i].folder / "objects.csv";
      if (std::filesystem::exists(file)) d.objects[i] = readObjectsCsv(file);
    }
  }
  return d;
}

}  // namespace voxmatch::io
