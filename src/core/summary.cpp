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
    std::size_t false_positives = 0;
    for (const Detection& d : episode.detections()) {
      false_positives += *d.object_id == kFalsePositiveObject ? 1 : 0;
    }
    s.ground_truth = groundTruth(detectionsPerObject(episode), false_positives);
  }
  return s;
}

std::vector<std::size_t> detectionsPerObject(const Episode& episode) {
  std::vector<std::size_t> per_object;
  if (!episode.hasGroundTruth()) return per_object;
  std::map<ObjectId, std::size_t> counts;
  for (const Detection& d : episode.detections()) {
    if (*d.object_id != kFalsePositiveObject) ++counts[*d.object_id];
  }
  per_object.reserve(counts.size());
  for (const auto& [id, n] : counts) per_object.push_back(n);
  return per_object;
}

SummaryTotal::SummaryTotal() {
  total_.episode = "total";
  total_.episodes = 0;
}

void SummaryTotal::add(const EpisodeSummary& episode,
                       std::span<const std::size_t> detections_per_object) {
  ++total_.episodes;
  total_.frames += episode.frames;
  total_.detections += episode.detections;
  total_.time_span_s += episode.time_span_s;
  total_.path_length_m += episode.path_length_m;
  total_.frames_with_detections += episode.frames_with_detections;
  total_.boxes_per_frame_max = std::max(total_.boxes_per_frame_max, episode.boxes_per_frame_max);
  if (episode.ground_truth) {
    per_object_.insert(per_object_.end(), detections_per_object.begin(),
                       detections_per_object.end());
    false_positives_ += episode.ground_truth->false_positive_detections;
  } else {
    all_truth_ = false;
  }
}

EpisodeSummary SummaryTotal::total() const {
  EpisodeSummary total = total_;
  total.boxes_per_frame_mean =
      total.frames > 0 ? static_cast<double>(total.detections) / static_cast<double>(total.frames)
                       : 0.0;
  if (all_truth_ && total.episodes > 0)
    total.ground_truth = groundTruth(per_object_, false_positives_);
  return total;
}

EpisodeSummary summarizeTotal(std::span<const Episode> episodes) {
  SummaryTotal total;
  for (const Episode& episode : episodes)
    total.add(summarize(episode), detectionsPerObject(episode));
  return total.total();
}

}  // namespace voxmatch
