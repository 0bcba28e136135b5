#pragma once
// Trajectory files.
//  - TUM: one pose per line, `timestamp tx ty tz qx qy qz qw` (seconds, metres, Hamilton
//    quaternion x y z w), world_from_body; '#' comment lines allowed.
//  - KITTI poses: 12 numbers per line, a row-major 3×4 [R|t]; line i is frame i.

#include <filesystem>
#include <string>
#include <vector>

#include "voxmatch/core/trajectory.hpp"

namespace voxmatch::io {

/// Reads a TUM trajectory. Throws DataError(file, line, …) for a wrong number of fields, a
/// malformed or non-finite number, a quaternion further than kQuaternionNormTolerance from
/// unit length (smaller deviations are normalised), a timestamp not strictly after the
/// previous one, or a file without poses.
[[nodiscard]] Trajectory readTumTrajectory(const std::filesystem::path& file);

/// TUM text of a trajectory, numbers written to read back exactly.
[[nodiscard]] std::string formatTumTrajectory(const Trajectory& trajectory);

/// Writes formatTumTrajectory() atomically.
void writeTumTrajectory(const std::filesystem::path& file, const Trajectory& trajectory);

/// Reads KITTI/ORB-SLAM 3×4 poses, one per line, rotations re-orthonormalised; throws
/// DataError for a line without 12 numbers, a bad number, a rotation block that is far from
/// a rotation (|RᵀR − I| > 1e-3), or an empty file.
[[nodiscard]] std::vector<Eigen::Isometry3d> readKittiPoses(const std::filesystem::path& file);

}  // namespace voxmatch::io
