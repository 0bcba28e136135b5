#include "voxmatch/sim/plot.hpp"

#include <string>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/sim/birds_eye.hpp"

namespace voxmatch::sim {
namespace {

constexpr int kMargin = 40;
constexpr int kLegendWidth = 190;

}  // namespace

std::array<std::uint8_t, 3> classColor(ObjectClass c) {
  // BGR, after the "tab20" palette's saturated half.
  static constexpr std::array<std::array<std::uint8_t, 3>, kObjectClassCount> kColors = {{
      {180, 119, 31},   // cable: blue
      {14, 127, 255},   // sock: orange
      {44, 160, 44},    // shoe: green
      {40, 39, 214},    // slipper: red
      {189, 103, 148},  // clothing: purple
      {75, 86, 140},    // towel: brown
      {194, 119, 227},  // pet_waste: pink
      {127, 127, 127},  // robot_dock: grey
      {34, 189, 188},   // toy: olive
      {207, 190, 23},   // pet_bowl: cyan
      {0, 0, 128},      // bag: maroon
      {128, 0, 0},      // power_strip: navy
  }};
  return kColors[static_cast<std::size_t>(c)];
}

std::vector<std::uint8_t> renderHomePng(const Scene& scene, const Trajectory* truth,
                                        const Trajectory* logged, double pixels_per_m) {
  BirdsEye canvas(scene.bounds, pixels_per_m, kMargin, kLegendWidth, 420, {235, 235, 235});
  canvas.rooms(scene, {255, 255, 255});
  for (const Furniture& f : scene.furniture) {
    if (!f.onLegs()) {
      canvas.fill(f.extent, {170, 170, 170});
      continue;
    }
    canvas.outline(f.extent, {120, 120, 120}, 1);
    for (const auto& part : f.parts) {
      if (part.z_min == 0.0) canvas.fill(part, {90, 90, 90});
    }
  }
  const Bgr site{0, 0, 220};
  for (const FalsePositiveSite& s : scene.false_positive_sites) {
    canvas.outline(s.extent, site, 1);
    const auto fp = s.extent.footprint();
    canvas.line(fp[0], fp[2], site, 1, true);
    canvas.line(fp[1], fp[3], site, 1, true);
  }
  const auto path = [&](const Trajectory& t, const Bgr& colour) {
    std::vector<Eigen::Vector2d> points;
    for (const auto& pose : t.poses()) points.push_back(pose.translation().head<2>());
    canvas.polyline(points, colour);
  };
  const Bgr truth_colour{60, 60, 60};
  const Bgr logged_colour{40, 140, 240};
  if (truth) path(*truth, truth_colour);
  if (logged) path(*logged, logged_colour);
  for (const SceneObject& o : scene.objects) {
    for (const auto& part : o.parts) canvas.fill(part, classColor(o.object_class));
  }
  canvas.walls(scene, {30, 30, 30});
  // Legend and scale bar.
  const Bgr black{0, 0, 0};
  int y = kMargin;
  const int x = canvas.legendX();
  canvas.text("objects", {x, y}, black, 0.5);
  for (std::size_t i = 0; i < kObjectClassCount; ++i) {
    y += 20;
    const auto c = static_cast<ObjectClass>(i);
    canvas.rectangle({x, y - 10}, {x + 14, y + 2}, classColor(c), -1);
    canvas.text(std::string(toString(c)), {x + 22, y}, black);
  }
  y += 30;
  canvas.lineInPixels({x, y - 4}, {x + 14, y - 4}, truth_colour, 2);
  canvas.text("true path", {x + 22, y}, black);
  y += 20;
  canvas.lineInPixels({x, y - 4}, {x + 14, y - 4}, logged_colour, 2);
  canvas.text("logged path", {x + 22, y}, black);
  y += 20;
  canvas.rectangle({x, y - 10}, {x + 14, y + 2}, site, 1);
  canvas.text("false-positive site", {x + 22, y}, black);
  y += 20;
  canvas.rectangle({x, y - 10}, {x + 14, y + 2}, {170, 170, 170}, -1);
  canvas.text("furniture", {x + 22, y}, black);
  y += 30;
  canvas.scaleBar({x, y});
  return canvas.png();
}

void plotHome(const std::filesystem::path& file, const Scene& scene, const Trajectory* truth,
              const Trajectory* logged, double pixels_per_m) {
  const auto png = renderHomePng(scene, truth, logged, pixels_per_m);
  io::writeFileAtomically(file,
                          std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace voxmatch::sim
