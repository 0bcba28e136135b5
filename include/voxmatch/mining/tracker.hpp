#pragma once
// Temporal continuity: a 2D tracker that links an episode's detections frame to frame.
//
// A camera logging at video rate boxes the same object in consecutive frames, and those boxes
// overlap in the image. The tracker follows each object through the frames of an episode in
// time order, in the manner of the IoU tracker (Bochinski, Eiselein, Sikora, AVSS 2017) with a
// constant-velocity box prediction as in SORT (Bewley et al., ICIP 2016):
//   - an active track predicts its box in the next frame by moving each box edge at the
//     per-frame velocity of its last two members (a track of one member predicts its box);
//   - in each frame, candidates (track, detection) of the same label whose IoU of the predicted
//     box with the detection's box reaches min_iou are taken greedily in descending IoU (ties
//     by the track's then the detection's index), each track and each detection at most once;
//   - a detection left over starts a new track; a track whose last member is more than
//     max_frame_gap frames back ends.
// Pure image geometry: it links moving objects as well as static ones, and needs no pose.

#include <cstdint>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/io/option_schema.hpp"

namespace voxmatch::mining {

struct TrackerOptions {
  /// IoU of a detection's box with a track's predicted box that continues the track.
  double min_iou = 0.3;
  /// A track continues across at most this many frames (indices into Episode::frames()) from
  /// its last member: 1 links consecutive frames only.
  int max_frame_gap = 3;

  /// Throws OptionError naming the field (by its schema key): track_min_iou not in (0, 1],
  /// track_max_frame_gap not in [1, 1000].
  void validate() const;
};

/// Every option of TrackerOptions (io/option_schema.hpp), keyed track_min_iou and
/// track_max_frame_gap as the voxel miner's options name them.
[[nodiscard]] const io::OptionSchema<TrackerOptions>& trackerOptionSchema();

/// Intersection over union of two boxes; 0 when either has no area.
[[nodiscard]] double boxIou(const Box& a, const Box& b);

/// The tracks of an episode: for each index into episode.detections(), the index of its track.
/// Tracks are numbered from 0 in the order they start (frame, then detection index), so the
/// result depends only on the episode and the options. O(frames · active tracks · boxes per
/// frame). Validates the options.
[[nodiscard]] std::vector<std::uint32_t> trackDetections(const Episode& episode,
                                                         const TrackerOptions& options);

}  // namespace voxmatch::mining
