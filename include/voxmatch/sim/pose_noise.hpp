#pragma once
// VSLAM-like error on a planar robot's trajectory: slow drift that grows with distance
// travelled (odometry scale error, heading and position random walks, gyro scale error while
// turning) plus per-frame jitter that does not accumulate.

#include "voxmatch/core/trajectory.hpp"
#include "voxmatch/sim/random.hpp"

namespace voxmatch::sim {

struct PoseNoiseOptions {
  /// Size of the drift, as a fraction of distance travelled (0.015: ~1.5 %): on a straight
  /// drive the position error grows at about this rate. Sets, per episode, an odometry scale
  /// error σ = 0.7·f and a gyro scale error σ = f/3, and per metre a heading random walk
  /// σ = 0.6·f rad/√m and a position random walk σ = 0.2·f m/√m. Over a coverage run, whose
  /// back-and-forth lanes cancel part of the scale error, less remains (docs/simulator.md).
  double drift_fraction = 0.015;
  double jitter_position_m = 0.003;  ///< per-frame σ in x and y (a third of it in z)
  double jitter_yaw_deg = 0.3;       ///< per-frame σ of yaw
  double jitter_tilt_deg = 0.1;      ///< per-frame σ of roll and pitch

  /// Throws OptionError naming a negative, non-finite or implausibly large (drift > 0.5,
  /// position jitter > 0.5 m, angles > 20°) field.
  void validate() const;
};

/// The logged trajectory for a true one (same timestamps). All-zero options give back a
/// planar truth (to rounding).
[[nodiscard]] Trajectory addPoseNoise(const Trajectory& truth, const PoseNoiseOptions& options,
                                      Rng& rng);

}  // namespace voxmatch::sim
