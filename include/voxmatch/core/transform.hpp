#pragma once
// Rigid-transform helpers. Poses are Eigen::Isometry3d named `a_from_b`: they map points in
// frame b to frame a (`p_in_a = a_from_b * p_in_b`). Quaternions are Hamilton and are stored
// x y z w in every file; Eigen's Quaternion(w, x, y, z) constructor takes w first, so always
// build them through the helpers here.

#include <Eigen/Geometry>
#include <optional>

namespace voxmatch {

/// Largest |‖q‖ − 1| accepted from a file; smaller deviations are normalised away, larger ones
/// are reported as errors.
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// Quaternion from components in file order (x y z w). Returns std::nullopt when the norm is
/// further than kQuaternionNormTolerance from 1 (or not finite); otherwise the normalised
/// quaternion.
[[nodiscard]] std::optional<Eigen::Quaterniond> quaternionFromXyzw(double x, double y, double z,
                                                                   double w);

/// The rigid transform with the given rotation (need not be normalised) and translation.
[[nodiscard]] Eigen::Isometry3d makeRigid(const Eigen::Quaterniond& rotation,
                                          const Eigen::Vector3d& translation);

/// Interpolates between two poses of the same pair of frames: translation linearly,
/// rotation by slerp (shortest arc). alpha = 0 gives a_from_b0, alpha = 1 gives a_from_b1;
/// alpha outside [0, 1] extrapolates.
[[nodiscard]] Eigen::Isometry3d interpolateRigid(const Eigen::Isometry3d& a_from_b0,
                                                 const Eigen::Isometry3d& a_from_b1, double alpha);

/// Heading of a pose about the world's z axis: the angle (radians, (−π, π]) of its x axis
/// projected onto the xy plane.
[[nodiscard]] double headingOf(const Eigen::Isometry3d& pose);

/// Angle in radians of the rotation that takes a's rotation to b's, in [0, π].
[[nodiscard]] double rotationAngleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

/// Builds an isometry from a 3×4 row-major [R|t] with R re-orthonormalised (nearest rotation
/// by SVD), as KITTI and ORB-SLAM files store them with limited precision.
[[nodiscard]] Eigen::Isometry3d rigidFromMatrix3x4(const Eigen::Matrix<double, 3, 4>& rt);

}  // namespace voxmatch
