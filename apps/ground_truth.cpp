#include "ground_truth.hpp"

#include "voxmatch/core/error.hpp"

namespace voxmatch::cli {

GroundTruthDataset readGroundTruthDataset(const std::filesystem::path& dataset,
                                          const io::ReadOptions& read, const std::string& purpose) {
  GroundTruthDataset d;
  std::vector<io::SessionReport> reports;
  d.episodes = io::readDataset(dataset, read, &reports);
  for (std::size_t i = 0; i < d.episodes.size(); ++i) {
    if (!d.episodes[i].hasGroundTruth()) {
      throw DataError(reports[i].folder / "detections.csv", 1,
                      "no ground truth to " + purpose + " against", "object_id column missing");
    }
  }
  d.objects.resize(d.episodes.size());
  for (std::size_t i = 0; i < d.episodes.size(); ++i) {
    const auto file = reports[i].folder / "objects.csv";
    if (std::filesystem::exists(file)) d.objects[i] = io::readObjectsCsv(file);
  }
  return d;
}

}  // namespace voxmatch::cli
