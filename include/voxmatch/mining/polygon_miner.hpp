#pragma once
// The 2D baseline of Pantazis & Salvaris, "Matching Multiple Perspectives for Efficient
// Representation Learning": every detection box is projected onto the floor by inverse
// perspective mapping (x_f = (P M)⁻¹ x_i, P = K [R|t], M the floor plane in the world), and
// boxes of different frames of one episode whose floor polygons overlap are positive pairs.
//
// The floor polygon of a box is the set of floor points (z = floor_z_m, world frame) that
// project inside the undistorted box and lie within `max_depth_m` of the camera, measured
// horizontally (from the point below the camera). It is the intersection of the box's
// viewing cone (four half-planes on the floor, one per box edge, which also removes
// everything above the horizon) with a 64-gon inscribed in the max-depth circle; a box
// whose bottom edge already lies beyond the maximum depth has none. See docs/method.md.

#include <optional>

#include "voxmatch/io/option_schema.hpp"
#include "voxmatch/mining/miner.hpp"

namespace voxmatch::mining {

struct PolygonMinerOptions {
  double max_depth_m = 0.7;  ///< the paper's best value; its study varies 0.5–1.0 m
  double min_iou = 0.0;      ///< 0: any overlap of positive area, as in the paper
  /// Pairs need frames at least this many frames apart in the episode's frame order
  /// (0 and 1 both mean: any two different frames).
  int min_frame_gap = 0;
  double floor_z_m = 0.0;  ///< height of the floor in the world frame
  /// Measure floor_z_m from each frame's body origin instead: the floor of frame i is the
  /// horizontal plane z = z(world_from_body(i)) + floor_z_m — the road below a vehicle whose
  /// world frame is not level with the road over a whole drive (KITTI: floor_z_m −0.93).
  bool floor_below_body = false;
  int circle_segments = 64;  ///< vertices of the max-depth circle

  /// Throws OptionError naming the field outside its range in polygonMinerOptionSchema():
  /// max_depth_m outside (0, 100], min_iou outside [0, 1], a negative min_frame_gap, a
  /// non-finite floor_z_m, circle_segments outside 8–1024.
  void validate() const;
};

/// Every option of PolygonMinerOptions: key, flag, unit, range, doc (io/option_schema.hpp).
[[nodiscard]] const io::OptionSchema<PolygonMinerOptions>& polygonMinerOptionSchema();

class PolygonMiner : public Miner {
 public:
  /// Validates the options.
  explicit PolygonMiner(PolygonMinerOptions options);
  [[nodiscard]] std::string name() const override { return "polygon"; }
  [[nodiscard]] std::string extraColumn() const override { return "overlap_area"; }
  /// Pairs whose floor polygons overlap with positive area and IoU ≥ min_iou; score = IoU,
  /// extra = intersection area (m²). No statistics, no map.
  [[nodiscard]] EpisodeMining mine(const Episode& episode,
                                   const MineRequest& request) const override;

 private:
  PolygonMinerOptions options_;
};

}  // namespace voxmatch::mining
