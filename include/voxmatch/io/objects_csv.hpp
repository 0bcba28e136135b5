#pragma once
// objects.csv: ground-truth objects of a simulated home (object_id,label,x,y,z,…,height,…;
// see docs/simulator.md). Read here for evaluation, which needs where each object is.

#include <filesystem>
#include <map>
#include <string>

#include <Eigen/Core>

#include "voxmatch/core/ids.hpp"

namespace voxmatch::io {

struct ObjectTruth {
  std::string label;
  /// Centre of the object (world, m): footprint centre x, y at half its height.
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};

/// Reads objects.csv (columns object_id, label, x, y, z, height required; others ignored).
/// Throws DataError(file, line, …) for a missing column, a malformed number, a negative or
/// duplicate object_id, a negative height.
[[nodiscard]] std::map<ObjectId, ObjectTruth> readObjectsCsv(const std::filesystem::path& file);

}  // namespace voxmatch::io
