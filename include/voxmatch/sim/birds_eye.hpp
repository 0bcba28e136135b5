#pragma once
// A bird's-eye picture on the world floor plane (north up: world +y points up in the picture),
// shared by the home plots (plot.hpp) and the voxel miner's map pictures: the world-to-pixel
// mapping, the drawing primitives, and the layers of a scene both draw. Colours are blue,
// green, red (OpenCV's order); OpenCV stays behind this header.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

using Bgr = std::array<std::uint8_t, 3>;

class BirdsEye {
 public:
  /// A picture of `extent` at `pixels_per_m`, with `margin_px` on every side, `legend_px` more
  /// on the right, and at least `min_height_px` tall, filled with `background`.
  BirdsEye(const Eigen::AlignedBox2d& extent, double pixels_per_m, int margin_px, int legend_px,
           int min_height_px, const Bgr& background);
  ~BirdsEye();
  BirdsEye(const BirdsEye&) = delete;
  BirdsEye& operator=(const BirdsEye&) = delete;

  /// The pixel of a floor point (rounded to the nearest).
  [[nodiscard]] Eigen::Vector2i px(const Eigen::Vector2d& p_in_world) const;
  /// x of the legend's left edge (10 px into the legend area).
  [[nodiscard]] int legendX() const;

  // In world coordinates (anti-aliased where it says so).
  void fill(const OrientedBox& box, const Bgr& colour);  ///< footprint, anti-aliased
  void outline(const OrientedBox& box, const Bgr& colour, int thickness);        ///< anti-aliased
  void polyline(const std::vector<Eigen::Vector2d>& points, const Bgr& colour);  ///< 1 px, AA
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Bgr& colour, int thickness,
            bool antialiased);
  /// The rooms filled, and the walls as lines 10 cm thick (at least 2 px).
  void rooms(const Scene& scene, const Bgr& colour);
  void walls(const Scene& scene, const Bgr& colour);

  // In pixels.
  void rectangle(const Eigen::Vector2i& a, const Eigen::Vector2i& b, const Bgr& colour,
                 int thickness);  ///< thickness < 0: filled
  void lineInPixels(const Eigen::Vector2i& a, const Eigen::Vector2i& b, const Bgr& colour,
                    int thickness);
  void text(const std::string& s, const Eigen::Vector2i& at, const Bgr& colour,
            double scale = 0.45);
  /// A 1 m scale bar with its label, from `at`.
  void scaleBar(const Eigen::Vector2i& at);

  /// The picture as PNG bytes.
  [[nodiscard]] std::vector<std::uint8_t> png() const;

 private:
  struct Image;
  Eigen::AlignedBox2d extent_;
  double ppm_;
  int margin_;
  int legend_;
  std::unique_ptr<Image> image_;
};

}  // namespace voxmatch::sim
