#include "voxmatch/core/summary.hpp"

#include <algorithm>
#include <map>
#include <unordered_map>

namespace voxmatch {
namespace {

double median(std::vector<std::size_t> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  if (n % 2 == 1) return static_cast<double>(values[n / 2]);
  return 0.5 * static_cast<double>(values[n / 2 - 1] + values[n / 2]);
}

// Detections per real object of one episode, and the number of false positives.
void countObjects(const Episode& episode, std::vector<std::size_t>& per_object,
                  std::size_t& false_positives) {
  std::map<ObjectId, std::size_t> counts;
  for (const Detection& d : episode.detections()) {
    if (*d.object_id == kFalsePositiveObject) {
      ++false_positives;
    } else {
      ++counts[*d.object_id];
    }
  }
  for (const auto& [id, n] : counts) per_object.push_back(n);
}

GroundTruthSummary groundTruth(const std::vector<std::size_t>& per_object,
                               std::size_t false_positives) {
  GroundTruthSummary truth;
  truth.objects = per_object.size();
  truth.detections_per_object_median = median(per_object);
  truth.detections_per_object_max =
      per_object.empty() ? 0 : *std::max_element(per_object.begin(), per_object.end());
  truth.false_positive_detections = false_positives;
  return truth;
}

}  // namespace

EpisodeSummary summarize(const Episode& episode) {
  EpisodeSummary s;
  s.episode = episode.id();
  s.frames = episode.frames().size();
  s.detections = episode.detections().size();
  const auto& frames = episode.frames();
  if (!frames.empty()) s.time_span_s = frames.back().timestamp_s - frames.front().timestamp_s;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    s.path_length_m +=
        (frames[i].world_from_body.translation() - frames[i - 1].world_from_body.translation())
            .norm();
  }
  std::unordered_map<FrameId, std::size_t> per_frame;
  for (const Detection& d : episode.detections()) ++per_frame[d.frame_id];
  s.frames_with_detections = per_frame.size();
  for (const auto& [id, n] : per_frame) s.boxes_per_frame_max = std::max(s.boxes_per_frame_max, n);
  if (s.frames > 0) {
    s.boxes_per_frame_mean = static_cast<double>(s.detections) / static_cast<double>(s.frames);
  }
  if (episode.hasGroundTruth()) {
    std::vector<std::size_t> per_object;
    std::size_t false_positives = 0;
    countObjects(episode, per_object, false_positives);
    s.ground_truth = groundTruth(per_object, false_positives);
  }
  return s;
}

EpisodeSummary summarizeTotal(std::span<const Episode> episodes) {
  EpisodeSummary total;
  total.episode = "total";
  total.episodes = episodes.size();
  std::vector<std::size_t> per_object;
  std::size_t false_positives = 0;
  bool all_truth = !episodes.empty();
  for (const Episode& episode : episodes) {
    const EpisodeSummary s = summarize(episode);
    total.frames += s.frames;
    total.detections += s.detections;
    total.time_span_s += s.time_span_s;
    total.path_length_m += s.path_length_m;
    total.frames_with_detections += s.frames_with_detections;
    total.boxes_per_frame_max = std::max(total.boxes_per_frame_max, s.boxes_per_frame_max);
    if (episode.hasGroundTruth()) {
      countObjects(episode, per_object, false_positives);
    } else {
      all_truth = false;
    }
  }
  if (total.frames > 0) {
    total.boxes_per_frame_mean =
        static_cast<double>(total.detections) / static_cast<double>(total.frames);
  }
  if (all_truth) total.ground_truth = groundTruth(per_object, false_positives);
  return total;
}

}  // namespace voxmatch
