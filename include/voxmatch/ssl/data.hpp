#pragma once
// The images a learner sees: every detection's crop of a dataset, its true class, and which
// sessions train and which test; and the positives a run trains with.
//
// Module `ssl` is its own library target (voxmatch::ssl) on libtorch; the core library does
// not depend on it. Tensors are CPU tensors.

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "voxmatch/core/ids.hpp"
#include "voxmatch/io/dataset.hpp"

namespace voxmatch::ssl {

/// One detection with a crop.
struct CropItem {
  std::size_t episode = 0;  ///< index into the dataset's episodes
  DetectionId detection;
  std::optional<ObjectId> object;  ///< ground truth, when the dataset has it (−1: false positive)
  /// The true class (objects.csv's label of its object; the detector's label when the dataset
  /// has no objects.csv), or −1 for a false positive: index into CropSet::classes.
  int label = -1;
  bool train = true;  ///< in a training session
};

/// Which sessions are held out: the last ⌈test_fraction × sessions⌉ in name order (at least
/// one, and at least one left to train on).
struct SplitOptions {
  double test_fraction = 0.2;
  /// Throws OptionError("test_fraction") outside (0, 1).
  void validate() const;
};

/// Every crop of a dataset, resized to image_size × image_size (area averaging or bilinear,
/// OpenCV) and held as uint8 [N, 3, S, S] (B, G, R).
struct CropSet {
  std::vector<std::string> episodes;  ///< episode ids, dataset order
  std::vector<std::string> classes;   ///< class names, sorted
  std::vector<CropItem> items;
  torch::Tensor images;  ///< uint8 [N, 3, S, S]
  int image_size = 0;
  std::size_t test_sessions = 0;

  /// Indices of the training (or test) items.
  [[nodiscard]] std::vector<std::int64_t> indices(bool train) const;
};

/// Reads the crops of `dataset` from `crop_root` (CROP_ROOT/EPISODE/crops/ID.png; the dataset
/// folder for simulate --appearance). Detections without a crop file are skipped. Throws
/// DataError for an unreadable crop (naming the file), OptionError for an image size outside
/// 8–256, and DataError when the dataset has fewer than two sessions or no crop at all.
[[nodiscard]] CropSet loadCropSet(const io::Dataset& dataset,
                                  const std::filesystem::path& crop_root, int image_size,
                                  const SplitOptions& split);

/// The positives each item may be paired with: item indices of the same episode.
using PositiveLists = std::vector<std::vector<std::int64_t>>;

/// From a mining run's positives.jsonl: every listed positive that has a crop. Throws
/// DataError(file, line, …) for a malformed line, an unknown episode or detection.
[[nodiscard]] PositiveLists readPositives(const std::filesystem::path& positives_jsonl,
                                          const io::Dataset& dataset, const CropSet& crops);

/// From ground truth: the other crops of the same object (none for false positives). Throws
/// DataError when the dataset has no object ids.
[[nodiscard]] PositiveLists truthPositives(const CropSet& crops);

/// Images [N, 3, S, S] as float in [0, 1].
[[nodiscard]] torch::Tensor toFloat(const torch::Tensor& images_uint8);

}  // namespace voxmatch::ssl
