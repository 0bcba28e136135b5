#pragma once
// The geometry of polygon matching (polygon_miner.hpp) on Boost.Geometry, exposed for tests
// and benchmarks; not part of the stable API.

#include <boost/geometry.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/episode.hpp"
#include "voxmatch/mining/polygon_miner.hpp"

namespace voxmatch::mining {

namespace bg = boost::geometry;
using FloorPoint = bg::model::d2::point_xy<double>;
/// Counter-clockwise, closed polygon in the world floor plane (x, y metres).
using FloorPolygon = bg::model::polygon<FloorPoint, false, true>;

/// The floor polygon of a box seen by `camera` at `world_from_camera`, or std::nullopt when
/// it is empty. Pure geometry, exact up to rounding for boxes inside the depth circle.
[[nodiscard]] std::optional<FloorPolygon> floorPolygon(const Camera& camera,
                                                       const Eigen::Isometry3d& world_from_camera,
                                                       const Box& box_px,
                                                       const PolygonMinerOptions& options);

/// Candidate pairs (i < j) of polygons whose bounding boxes intersect, from a Boost.Geometry
/// R-tree: never all pairs. `frame_of[i]` is polygon i's frame index; pairs within one frame
/// or closer than min_frame_gap are left out.
[[nodiscard]] std::vector<std::pair<std::size_t, std::size_t>> candidatePairs(
    const std::vector<FloorPolygon>& polygons, const std::vector<std::size_t>& frame_of,
    int min_frame_gap);

/// Area of the intersection and IoU of two polygons (Boost.Geometry).
struct Overlap {
  double intersection_m2 = 0.0;
  double iou = 0.0;
};
[[nodiscard]] Overlap overlap(const FloorPolygon& a, const FloorPolygon& b);

}  // namespace voxmatch::mining
