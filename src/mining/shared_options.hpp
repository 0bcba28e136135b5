#pragma once
// The options both miners share (depth, frame gap, floor), one spec each.

#include <limits>

#include "voxmatch/io/option_schema.hpp"
#include "voxmatch/mining/miner.hpp"

namespace voxmatch::mining::detail {

template <typename Options>
void addSharedOptions(io::OptionSchema<Options>& schema) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  schema.push_back(io::fieldSpec("max_depth_m", "max-depth", "m",
                                 "maximum depth, horizontal distance from the camera",
                                 kMaxDepthRange, &Options::max_depth_m));
  schema.push_back(io::fieldSpec("min_frame_gap", "min-frame-gap", "",
                                 "pairs need frames at least this far apart",
                                 {0.0, kInf, false, false}, &Options::min_frame_gap));
  schema.push_back(io::fieldSpec("floor_z_m", "floor-z", "m", "floor height in the world frame", {},
                                 &Options::floor_z_m));
  schema.push_back(io::fieldSpec(
      "floor_below_body", "floor-below-body", "",
      "measure floor_z_m from each frame's body origin (road data: the road below the vehicle)", {},
      &Options::floor_below_body));
}

}  // namespace voxmatch::mining::detail
