#pragma once
// Viewing frusta of detection boxes and the voxels whose centres lie inside them.
//
// Voxels are the cells of a regular grid of edge `voxel_size_m` aligned with the world axes,
// indexed by integers (i, j, k) with centres ((i + ½) s, (j + ½) s, (k + ½) s) — the same
// cells as an octomap::OcTree of that resolution (OcTreeKey = index + 2¹⁵).
//
// A detection's frustum is the set of points that project inside its (undistorted) box:
// four half-spaces through the camera centre, one per box edge. It is bounded like polygon
// matching is, by horizontal distance from the camera (near_m ≤ d ≤ max_depth_m), and, for
// floor robots, by the floor slab z ∈ [floor_z_m, floor_z_m + slab_height_m].
//
// Floor-contact bound (optional, boundByFloorContact): an object resting on the floor touches
// it where the rays through the box's bottom corners meet the floor (nearer when the box is
// truncated at the image border or its bottom is hidden, never farther), so it lies no
// farther than that contact line plus its own depth, and — when the bottom edge is the true
// contact — no nearer than the line less a margin. Both bounds are vertical half-spaces.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/episode.hpp"

namespace voxmatch::mining {

using VoxelIndex = Eigen::Vector3i;

struct FrustumBounds {
  double voxel_size_m = 0.02;
  double near_m = 0.05;
  double max_depth_m = 0.7;
  bool floor_slab = true;
  double floor_z_m = 0.0;
  double slab_height_m = 0.3;
};

struct Frustum {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  /// Inward normals of the four edge planes through the eye: p is inside when
  /// normal · (p − eye) ≥ 0 for all four.
  std::array<Eigen::Vector3d, 4> normals{};
  /// World directions of the rays through the box corners (undistorted): top-left, top-right,
  /// bottom-right, bottom-left (image rows grow downwards).
  std::array<Eigen::Vector3d, 4> rays{};
  /// Floor-contact bound: p is inside only when
  /// contact_near_limit ≤ contact_normal · (p_x, p_y) ≤ contact_limit.
  /// Unbounded (zero normal, infinite limits) unless boundByFloorContact set it.
  Eigen::Vector2d contact_normal = Eigen::Vector2d::Zero();
  double contact_limit = std::numeric_limits<double>::infinity();
  double contact_near_limit = -std::numeric_limits<double>::infinity();
};

/// The frustum of a box seen by `camera` at `world_from_camera` (box corners undistorted).
[[nodiscard]] Frustum makeFrustum(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                                  const Box& box_px);

/// Bounds the frustum by the floor contact of its box. The contact line is where the rays
/// through the two bottom corners meet the floor z = floor_z_m; points farther than
/// `object_depth_m` beyond it (horizontally, across the line, away from the eye) are outside,
/// and, when `near_margin_m` is given, so are points more than that nearer than it. Leaves the
/// frustum unbounded when a bottom ray does not descend to the floor (a box bottom at or above
/// the horizon) or the eye is not above the floor; requires object_depth_m > 0 and
/// near_margin_m ≥ 0.
void boundByFloorContact(Frustum& frustum, double floor_z_m, double object_depth_m,
                         std::optional<double> near_margin_m = std::nullopt);

/// How high the box's top edge stands above the floor z = floor_z_m over the box's floor
/// contact: on each side of the box, the ray through the top corner taken at the horizontal
/// distance at which the ray through the bottom corner below it meets the floor; the mean of
/// the two sides. For an object resting on the floor whose top and bottom the box spans, this
/// is its height as seen from that view, in metres. nullopt where boundByFloorContact finds no
/// contact (a bottom ray that does not descend, an eye not above the floor).
[[nodiscard]] std::optional<double> heightAtFloorContact(const Frustum& frustum, double floor_z_m);

/// Where the box's object stands on the floor z = floor_z_m, seen from this view alone: the
/// midpoint of its floor-contact line (where the rays through the two bottom corners meet the
/// floor, as in boundByFloorContact) moved away from the eye, horizontally, by half that line's
/// length — the centre of a footprint as deep as the box is wide. nullopt where
/// boundByFloorContact finds no contact (a bottom ray that does not descend, an eye not above
/// the floor).
[[nodiscard]] std::optional<Eigen::Vector2d> footprintCentreAtFloorContact(const Frustum& frustum,
                                                                           double floor_z_m);

/// Whether a point lies inside the frustum and the bounds — the brute-force predicate.
[[nodiscard]] bool insideBounded(const Frustum& frustum, const FrustumBounds& bounds,
                                 const Eigen::Vector3d& p);

/// Centre of a voxel.
[[nodiscard]] inline Eigen::Vector3d voxelCenter(const VoxelIndex& v, double voxel_size_m) {
  return (v.cast<double>().array() + 0.5).matrix() * voxel_size_m;
}

/// Calls f(i, j, k) once for every voxel whose centre lies inside the bounded frustum,
/// column by column: for each (i, j) column within max_depth_m of the eye (and inside the
/// floor-contact bound) the admissible z interval is solved from the four planes (each linear
/// in z) and the slab, so no voxel outside is visited. Cost O(rows of the depth square +
/// columns of the frustum's footprint + voxels inside).
template <typename F>
void forEachVoxelInFrustum(const Frustum& frustum, const FrustumBounds& b, F&& f);

/// The z range a column may span: the floor slab, or without it ±1 km around the eye (finite,
/// so that the column bounds stay finite).
[[nodiscard]] inline std::pair<double, double> columnZRange(const Frustum& frustum,
                                                            const FrustumBounds& b) {
  if (b.floor_slab) return {b.floor_z_m, b.floor_z_m + b.slab_height_m};
  return {frustum.eye.z() - 1e3, frustum.eye.z() + 1e3};
}

/// Which columns forEachColumnInFrustum examines: every column of the square of side
/// 2 max_depth_m around the eye (the definition), or in each row of it only the range that
/// FrustumFootprint finds can be non-empty (the same columns found, in the same order, at a
/// cost that grows with the frustum's footprint instead of the square).
enum class ColumnScan { kSquare, kFootprint };

/// The columns of forEachVoxelInFrustum: g(i, j, k0, k1) for every (i, j) column holding the
/// voxels k0..k1 (k0 ≤ k1) inside the bounded frustum, rows i ascending, then j ascending.
template <ColumnScan kScan = ColumnScan::kFootprint, typename G>
void forEachColumnInFrustum(const Frustum& frustum, const FrustumBounds& b, G&& g);

/// A bounded frustum's footprint on the grid, row by row: columns(i, j_min, j_max) is a range
/// [first, last] of columns j of row i, within [j_min, j_max], outside which no column's centre
/// lies in the bounded frustum — the row's chord of the depth disc, of the floor-contact band
/// and of the region where the four planes and the slab leave a z interval, each widened by far
/// more than the rounding of forEachColumnInFrustum's column test, and by a column on either
/// side. Empty when first > last. Rows are those of the square forEachColumnInFrustum scans.
class FrustumFootprint {
 public:
  FrustumFootprint(const Frustum& frustum, const FrustumBounds& b);
  [[nodiscard]] std::pair<int, int> columns(int i, int j_min, int j_max) const;

 private:
  struct Constraint {  // a · dy ≤ rhs + rhs_per_dx · dx, dx and dy from the eye
    double a, rhs, rhs_per_dx;
  };
  std::array<Constraint, 16> constraints_{};
  std::size_t count_ = 0;
  double voxel_size_m_ = 0.0, eye_x_ = 0.0, eye_y_ = 0.0, far2_ = 0.0, disc_slack_ = 0.0;
};

/// How many voxels forEachVoxelInFrustum visits, in O(columns).
[[nodiscard]] std::uint64_t countVoxelsInFrustum(const Frustum& frustum, const FrustumBounds& b);

/// The same voxels as a list (for tests and tools).
[[nodiscard]] std::vector<VoxelIndex> voxelsInFrustum(const Frustum& frustum,
                                                      const FrustumBounds& b);

// --- implementation -------------------------------------------------------------------------

template <typename F>
void forEachVoxelInFrustum(const Frustum& frustum, const FrustumBounds& b, F&& f) {
  forEachColumnInFrustum(frustum, b, [&](int i, int j, int k0, int k1) {
    for (int k = k0; k <= k1; ++k) f(i, j, k);
  });
}

template <ColumnScan kScan, typename G>
void forEachColumnInFrustum(const Frustum& frustum, const FrustumBounds& b, G&& g) {
  const double s = b.voxel_size_m;
  const Eigen::Vector3d& e = frustum.eye;
  const int i0 = static_cast<int>(std::floor((e.x() - b.max_depth_m) / s - 0.5)) - 1;
  const int i1 = static_cast<int>(std::ceil((e.x() + b.max_depth_m) / s - 0.5)) + 1;
  const int j0 = static_cast<int>(std::floor((e.y() - b.max_depth_m) / s - 0.5)) - 1;
  const int j1 = static_cast<int>(std::ceil((e.y() + b.max_depth_m) / s - 0.5)) + 1;
  const auto [z_floor, z_ceiling] = columnZRange(frustum, b);
  const double near2 = b.near_m * b.near_m;
  const double far2 = b.max_depth_m * b.max_depth_m;
  [[maybe_unused]] const FrustumFootprint footprint(frustum, b);
  for (int i = i0; i <= i1; ++i) {
    const double dx = (i + 0.5) * s - e.x();
    int first = j0, last = j1;
    if constexpr (kScan == ColumnScan::kFootprint)
      std::tie(first, last) = footprint.columns(i, j0, j1);
    for (int j = first; j <= last; ++j) {
      const double dy = (j + 0.5) * s - e.y();
      const double d2 = dx * dx + dy * dy;
      if (d2 < near2 || d2 > far2) continue;
      if (frustum.contact_normal.x() * (i + 0.5) * s + frustum.contact_normal.y() * (j + 0.5) * s >
              frustum.contact_limit ||
          frustum.contact_normal.x() * (i + 0.5) * s + frustum.contact_normal.y() * (j + 0.5) * s <
              frustum.contact_near_limit) {
        continue;
      }
      double lo = z_floor;
      double hi = z_ceiling;
      bool empty = false;
      for (const Eigen::Vector3d& n : frustum.normals) {
        // n · (p − e) ≥ 0  ⇔  n_z (z − e_z) ≥ −(n_x dx + n_y dy)
        const double c = -(n.x() * dx + n.y() * dy);
        if (n.z() > 0.0) {
          lo = std::max(lo, e.z() + c / n.z());
        } else if (n.z() < 0.0) {
          hi = std::min(hi, e.z() + c / n.z());
        } else if (c > 0.0) {
          empty = true;
        }
      }
      if (empty || lo > hi) continue;
      const int k0 = static_cast<int>(std::ceil(lo / s - 0.5));
      const int k1 = static_cast<int>(std::floor(hi / s - 0.5));
      if (k0 <= k1) g(i, j, k0, k1);
    }
  }
}

}  // namespace voxmatch::mining
