#pragma once
// Bird's-eye picture of a simulated home, drawn with OpenCV: walls, doorways, furniture
// (solid pieces filled, legged ones outlined with their legs), clutter objects coloured by
// class, false-positive sites, the true path and the logged (drifting) path, a legend and a
// 1 m scale bar.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "voxmatch/core/trajectory.hpp"
#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

/// BGR colour of a class in plots (12 distinct hues).
[[nodiscard]] std::array<std::uint8_t, 3> classColor(ObjectClass c);

/// PNG bytes of the home at `pixels_per_m` (north up: world +y points up in the picture).
/// Either trajectory may be null.
[[nodiscard]] std::vector<std::uint8_t> renderHomePng(const Scene& scene, const Trajectory* truth,
                                                      const Trajectory* logged,
                                                      double pixels_per_m = 100.0);

/// Writes renderHomePng() atomically to `file`.
void plotHome(const std::filesystem::path& file, const Scene& scene, const Trajectory* truth,
              const Trajectory* logged, double pixels_per_m = 100.0);

}  // namespace voxmatch::sim
