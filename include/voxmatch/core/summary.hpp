#pragma once
// Descriptive statistics of episodes, as printed by `voxmatch info`.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"

namespace voxmatch {

/// Ground-truth figures; present only when every detection carries an object_id.
struct GroundTruthSummary {
  std::size_t objects = 0;  ///< distinct object ids >= 0 that were detected at least once
  /// Views per object: the distribution of detections per detected object (percentiles by
  /// linear interpolation between order statistics).
  std::size_t detections_per_object_min = 0;
  double detections_per_object_p10 = 0.0;
  double detections_per_object_p25 = 0.0;
  double detections_per_object_median = 0.0;
  double detections_per_object_p75 = 0.0;
  double detections_per_object_p90 = 0.0;
  std::size_t detections_per_object_max = 0;
  std::size_t false_positive_detections = 0;  ///< object_id == -1
};

struct EpisodeSummary {
  std::string episode;  ///< episode id; "total" for the dataset total
  std::size_t episodes = 1;
  std::size_t frames = 0;
  std::size_t detections = 0;
  double time_span_s = 0.0;    ///< last minus first frame timestamp (summed in the total)
  double path_length_m = 0.0;  ///< sum of distances between consecutive frame positions
  double boxes_per_frame_mean = 0.0;
  std::size_t boxes_per_frame_max = 0;
  std::size_t frames_with_detections = 0;
  std::optional<GroundTruthSummary> ground_truth;
};

[[nodiscard]] EpisodeSummary summarize(const Episode& episode);

/// Detections of each real object (object_id ≥ 0) of an episode with ground truth, in object
/// id order; empty without ground truth.
[[nodiscard]] std::vector<std::size_t> detectionsPerObject(const Episode& episode);

/// The dataset total, built one episode at a time, so that a dataset can be summarised while
/// it is read and its episodes let go: counts, spans and lengths are summed; per-object
/// figures are over every (episode, object) pair; ground truth is present only when every
/// episode added has it (and there is at least one). Memory: one count per object.
class SummaryTotal {
 public:
  SummaryTotal();
  /// Adds an episode's summary (summarize) and its detectionsPerObject.
  void add(const EpisodeSummary& episode, std::span<const std::size_t> detections_per_object);
  /// The total of the episodes added so far, with episode "total".
  [[nodiscard]] EpisodeSummary total() const;

 private:
  EpisodeSummary total_;
  std::vector<std::size_t> per_object_;
  std::size_t false_positives_ = 0;
  bool all_truth_ = true;
};

/// The SummaryTotal of the episodes.
[[nodiscard]] EpisodeSummary summarizeTotal(std::span<const Episode> episodes);

}  // namespace voxmatch
