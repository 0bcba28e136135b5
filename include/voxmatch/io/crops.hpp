#pragma once
// Detection crops: the square window a crop covers, cutting it from a frame, and where crops
// live in a dataset. Layout (see docs/dataset-format.md): SESSION/crops/DETECTION_ID.png
// under a crop root (the dataset itself for simulate --appearance, the --out folder of
// voxmatch crops), every crop the same size.

#include <filesystem>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/core/image.hpp"
#include "voxmatch/io/dataset.hpp"

namespace voxmatch::io {

struct CropOptions {
  int size_px = 64;     ///< side of the square crop
  double margin = 0.1;  ///< context on each side, as a fraction of the box's longer side

  /// Throws OptionError naming the field: a size outside 8–1024 px, a margin outside [0, 2].
  void validate() const;
};

/// The square window of a crop: centred on the box, side = longer box side × (1 + 2 margin).
/// It may reach past the image.
[[nodiscard]] Box cropWindow(const Box& box, double margin);

/// The window of `frame` resampled to size × size: its edges rounded to whole pixels, black
/// where it lies outside the frame, shrunk by area averaging or enlarged bilinearly (OpenCV).
/// Throws std::invalid_argument for an empty frame, a non-finite or empty window or a size
/// outside 1–4096.
[[nodiscard]] Image cutCrop(const Image& frame, const Box& window, int size_px);

/// A crop's path relative to the crop root: SESSION/crops/ID.png.
[[nodiscard]] std::string cropPath(const Episode& episode, DetectionId detection);

/// Which detections of a dataset have a crop file. An episode without a crops/ folder has
/// none.
class CropIndex {
 public:
  CropIndex() = default;
  /// Lists FOLDER/crops/ once per episode, `session_folders[i]` the folder of episodes[i]
  /// (its session folder, or CROP_ROOT/EPISODE): regular files named ID.png of a detection
  /// of the episode. Throws std::invalid_argument when the spans differ in length.
  [[nodiscard]] static CropIndex scan(std::span<const Episode> episodes,
                                      std::span<const std::filesystem::path> session_folders);
  /// cropPath() when episode `episode` (index into the scanned span) has that crop.
  [[nodiscard]] std::optional<std::string> path(std::size_t episode, DetectionId detection) const;
  /// Number of crops found.
  [[nodiscard]] std::size_t size() const;

 private:
  std::vector<std::string> episode_ids_;
  std::vector<std::set<DetectionId>> crops_;
};

struct CropRun {
  std::size_t crops = 0;   ///< crops written
  std::size_t frames = 0;  ///< frames read
};

/// Cuts every detection's crop from the image its frame names in frames.csv (relative to the
/// session folder) and writes OUT/EPISODE/crops/ID.png (`out` must exist; files are written in
/// place, so `out` is meant to be a StagedFolder's path). Every image is checked before any is
/// decoded: throws DataError(SESSION/frames.csv, line of the frame, …) for a frame that holds
/// detections but names no image, an image that is missing, not a regular file or larger than 64
/// MiB, and, while cutting, one that cannot be decoded or is not of camera.yaml's size. `threads` ≤
/// 0 uses every core; the bytes written are the same for any number.
CropRun writeDatasetCrops(const Dataset& dataset, const std::filesystem::path& out,
                          const CropOptions& options, int threads);

}  // namespace voxmatch::io
