#pragma once
// The one rule for a box cut by the image border: a detector clips the box of a truncated
// object at the border, so a box edge within `border_px` of a border is taken as cut there
// (the object goes on beyond it). Used by the voxel miner (a box whose bottom edge is cut
// hides its floor contact) and by the calibration (a cut box does not bound its object).

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/episode.hpp"

namespace voxmatch {

/// The default distance to a border within which a box edge is cut by it, px.
inline constexpr double kImageBorderPx = 2.0;

/// Which box edges lie within `border_px` of their image border (x_min ≤ border_px,
/// y_min ≤ border_px, x_max ≥ width − border_px, y_max ≥ height − border_px).
struct BorderCut {
  bool left = false;
  bool top = false;
  bool right = false;
  bool bottom = false;
  [[nodiscard]] bool any() const { return left || top || right || bottom; }
};

[[nodiscard]] BorderCut borderCut(const Box& box_px, const Camera& camera,
                                  double border_px = kImageBorderPx);

}  // namespace voxmatch
