#include "voxmatch/mining/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::mining {
namespace {

struct Track {
  std::uint32_t id = 0;
  std::size_t last_frame = 0;
  Box last;
  // Per-frame velocity of each edge (x_min, y_min, x_max, y_max), from the last two members.
  Box velocity;
  std::string label;
};

Box predicted(const Track& t, std::size_t frame) {
  const double k = static_cast<double>(frame - t.last_frame);
  return {t.last.x_min + k * t.velocity.x_min, t.last.y_min + k * t.velocity.y_min,
          t.last.x_max + k * t.velocity.x_max, t.last.y_max + k * t.velocity.y_max};
}

}  // namespace

const io::OptionSchema<TrackerOptions>& trackerOptionSchema() {
  static const io::OptionSchema<TrackerOptions> schema = [] {
    io::OptionSchema<TrackerOptions> s;
    s.push_back(io::fieldSpec("track_min_iou", "track-min-iou", "",
                              "voxel: IoU with a track's predicted box that continues it",
                              {0.0, 1.0, true, false}, &TrackerOptions::min_iou));
    s.push_back(io::fieldSpec("track_max_frame_gap", "track-max-frame-gap", "",
                              "voxel: frames a track may skip", {1.0, 1000.0},
                              &TrackerOptions::max_frame_gap));
    return s;
  }();
  return schema;
}

void TrackerOptions::validate() const { io::checkRanges(trackerOptionSchema(), *this); }

double boxIou(const Box& a, const Box& b) {
  if (!(a.width() > 0.0 && a.height() > 0.0 && b.width() > 0.0 && b.height() > 0.0)) return 0.0;
  const double w = std::min(a.x_max, b.x_max) - std::max(a.x_min, b.x_min);
  const double h = std::min(a.y_max, b.y_max) - std::max(a.y_min, b.y_min);
  if (!(w > 0.0 && h > 0.0)) return 0.0;
  const double inter = w * h;
  return inter / (a.area() + b.area() - inter);
}

std::vector<std::uint32_t> trackDetections(const Episode& episode, const TrackerOptions& options) {
  options.validate();
  const auto& dets = episode.detections();
  // Detections per frame, in detection index order.
  std::vector<std::vector<std::uint32_t>> by_frame(episode.frames().size());
  for (std::size_t d = 0; d < dets.size(); ++d) {
    by_frame[*episode.frameIndex(dets[d].frame_id)].push_back(static_cast<std::uint32_t>(d));
  }
  std::vector<std::uint32_t> track_of(dets.size(), 0);
  std::vector<Track> active;
  std::uint32_t next_id = 0;
  const auto gap = static_cast<std::size_t>(options.max_frame_gap);
  for (std::size_t f = 0; f < by_frame.size(); ++f) {
    std::erase_if(active, [&](const Track& t) { return f - t.last_frame > gap; });
    const auto& here = by_frame[f];
    if (here.empty()) continue;
    // Candidates (IoU, track index, detection position), best first.
    std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;
    for (std::size_t t = 0; t < active.size(); ++t) {
      const Box prediction = predicted(active[t], f);
      for (std::size_t i = 0; i < here.size(); ++i) {
        const Detection& d = dets[here[i]];
        if (d.label != active[t].label) continue;
        const double iou = boxIou(prediction, d.box_px);
        if (iou >= options.min_iou) candidates.emplace_back(iou, t, i);
      }
    }
    std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
      if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
      return std::tie(std::get<1>(a), std::get<2>(a)) < std::tie(std::get<1>(b), std::get<2>(b));
    });
    std::vector<bool> track_taken(active.size(), false);
    std::vector<bool> detection_taken(here.size(), false);
    std::vector<std::pair<std::size_t, std::size_t>> matches;
    for (const auto& [iou, t, i] : candidates) {
      if (track_taken[t] || detection_taken[i]) continue;
      track_taken[t] = detection_taken[i] = true;
      matches.emplace_back(t, i);
    }
    for (const auto& [t, i] : matches) {
      Track& track = active[t];
      const Box& box = dets[here[i]].box_px;
      const double k = static_cast<double>(f - track.last_frame);
      track.velocity = {(box.x_min - track.last.x_min) / k, (box.y_min - track.last.y_min) / k,
                        (box.x_max - track.last.x_max) / k, (box.y_max - track.last.y_max) / k};
      track.last = box;
      track.last_frame = f;
      track_of[here[i]] = track.id;
    }
    for (std::size_t i = 0; i < here.size(); ++i) {
      if (detection_taken[i]) continue;
      const Detection& d = dets[here[i]];
      active.push_back({next_id, f, d.box_px, Box{}, d.label});
      track_of[here[i]] = next_id++;
    }
  }
  return track_of;
}

}  // namespace voxmatch::mining
