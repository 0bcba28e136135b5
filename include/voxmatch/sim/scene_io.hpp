#pragma once
// Ground-truth files of a simulated home.
//
// objects.csv — one row per clutter object:
//   object_id,label,x,y,z,yaw,length,width,height,parts,group
//   x, y: footprint centre (world, m); z: bottom (0, on the floor); yaw: radians about +z;
//   length ≥ width along the object's own axes; for cables length is the summed length of
//   their `parts` pieces and x, y, yaw describe the straight line between the ends; group:
//   objects placed together, or -1.
// scene.json — the whole home for plotting and checks: bounds, rooms, walls (a, b,
//   thickness, height), doorways, furniture (type, extent, parts), objects (id, label,
//   extent, parts, group) and false_positive_sites; every box as
//   {"center": [x, y], "yaw": rad, "half_extent": [hx, hy], "z": [z_min, z_max]}.

#include <filesystem>
#include <string>

#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

[[nodiscard]] std::string formatObjectsCsv(const Scene& scene);
[[nodiscard]] std::string formatSceneJson(const Scene& scene);

/// Reads scene.json back (the inverse of formatSceneJson); throws DataError naming the file
/// and the JSON location of a missing or mistyped field.
[[nodiscard]] Scene readSceneJson(const std::filesystem::path& file);

}  // namespace voxmatch::sim
