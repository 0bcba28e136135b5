#pragma once
// Guided matching (private to calib): after a solve, every detection that matches a
// landmark's prediction joins it.

#include <cstddef>
#include <span>
#include <vector>

#include "problem.hpp"

namespace voxmatch::calib::detail {

// Guided matching's associations: per episode, the group of each detection.
struct GuidedMatches {
  std::vector<std::vector<std::size_t>> groups;
  std::size_t near_border = 0;  ///< matched a landmark, predicted near a border: left out
};

// Guided matching: the detections (untruncated) whose box matches a landmark's prediction in
// its frame — the top and bottom centres with the floor residual, the centre without, within
// guided_gate in whitened RMS, and (cuboid model) its predicted box not near an image border —
// become that landmark's group, each detection and landmark taking its best match in a frame;
// the others become groups of one. For collect().
[[nodiscard]] GuidedMatches guidedGroups(std::span<const Associations> associations,
                                         const Camera& camera, const RefinerOptions& o,
                                         const Data& data, const Solution& s);

}  // namespace voxmatch::calib::detail
