#include "voxmatch/core/summary.hpp"

#include <algorithm>
#include <map>
#include <unordered_map>

namespace voxmatch {
namespace {

// Percentile q ∈ [0, 1] of sorted values, interpolating linearly between order statistics
// (q = 0.5 is the usual median).
double percentile(const std::vector<std::size_t>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(position);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = position - static_cast<double>(lo);
  return (1.0 - frac) * static_cast<double>(sorted[lo]) + frac * static_cast<double>(sorted[hi]);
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

GroundTruthSummary groundTruth(std::vector<std::size_t> per_object, std::size_t false_positives) {
  std::sort(per_object.begin(), per_object.end());
  GroundTruthSummary truth;
  truth.objects = per_object.size();
  if (!per_object.empty()) {
    truth.detections_per_object_min = per_object.front();
    truth.detections_per_object_max = per_object.back();
  }
  truth.detections_per_object_p10 = percentile(per_object, 0.10);
  truth.detections_per_object_p25 = percentile(per_object, 0.25);
  truth.detections_per_object_median = percentile(per_object, 0.50);
  truth.detections_per_object_p75 = percentile(per_object, 0.75);
  truth.detections_per_object_p90 = percentile(per_object, 0.90);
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
