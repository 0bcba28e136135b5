#include "voxmatch/core/image_border.hpp"

namespace voxmatch {

BorderCut borderCut(const Box& box_px, const Camera& camera, double border_px) {
  return {box_px.x_min <= border_px, box_px.y_min <= border_px,
          box_px.x_max >= camera.width_px - border_px,
          box_px.y_max >= camera.height_px - border_px};
}

}  // namespace voxmatch
