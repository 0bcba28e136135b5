#pragma once
// A robot vacuum's coverage path through a simulated home: per room, one loop along the
// walls, then boustrophedon lanes, with grid A* (8-connected, then shortcut) between
// them and from room to room; driven at constant speed, turning in place.

#include <optional>
#include <vector>

#include "voxmatch/core/trajectory.hpp"
#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

struct CoverageOptions {
  double robot_radius_m = 0.17;  ///< a typical robot vacuum's footprint (34 cm across)
  double clearance_m = 0.02;     ///< extra margin kept from every obstacle
  double lane_spacing_m = 0.35;  ///< about the robot's width
  double speed_mps = 0.3;
  double turn_rate_radps = 1.5;     ///< turning in place, ~86°/s
  double grid_resolution_m = 0.05;  ///< planning grid
  bool wall_following = true;       ///< one loop along the walls of each room before the lanes

  /// Throws OptionError naming the field when a value is not positive or out of range.
  void validate() const;
};

/// Free space for the robot's centre: cells every point of which is at least `inflation_m`
/// (robot radius + clearance) from every wall, solid furniture, furniture leg and clutter
/// object, inside the home.
class OccupancyGrid {
 public:
  OccupancyGrid(const Scene& scene, double resolution_m, double inflation_m);

  [[nodiscard]] bool isFree(const Eigen::Vector2d& p_xy) const;
  /// Whether p is free and in the largest connected (4-neighbour) free region, where the
  /// coverage path runs.
  [[nodiscard]] bool reachable(const Eigen::Vector2d& p_xy) const;
  /// Whether every point of the segment is free (sampled at a quarter of the resolution).
  [[nodiscard]] bool segmentFree(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  /// Shortest free path (A*, octile metric), shortened by skipping waypoints in line of
  /// sight; includes a and b. std::nullopt when either end is blocked or b is unreachable.
  [[nodiscard]] std::optional<std::vector<Eigen::Vector2d>> path(const Eigen::Vector2d& a,
                                                                 const Eigen::Vector2d& b) const;
  /// The reachable cell centre nearest to p within `radius_m`, if any.
  [[nodiscard]] std::optional<Eigen::Vector2d> nearestReachable(const Eigen::Vector2d& p,
                                                                double radius_m) const;
  [[nodiscard]] double resolution() const { return resolution_; }

 private:
  [[nodiscard]] bool cellFree(int ix, int iy) const;
  [[nodiscard]] Eigen::Vector2d cellCenter(int ix, int iy) const;
  [[nodiscard]] std::pair<int, int> cellOf(const Eigen::Vector2d& p) const;
  [[nodiscard]] int componentOf(int ix, int iy) const;
  void labelComponents();

  Eigen::Vector2d origin_;
  double resolution_;
  int nx_ = 0;
  int ny_ = 0;
  std::vector<std::uint8_t> free_;
  std::vector<std::int32_t> component_;  ///< label per cell, -1 when blocked
  std::int32_t main_component_ = -1;
};

/// The planned path as waypoints (metres, world floor plane); consecutive points are joined
/// by straight free segments, all in the largest connected free region (pockets closed off
/// by furniture or clutter are not visited). Throws std::runtime_error when the home has no
/// free space.
[[nodiscard]] std::vector<Eigen::Vector2d> planCoverage(const Scene& scene,
                                                        const CoverageOptions& options);

/// Drives the waypoints: turn in place to face the next one, then drive straight to it
/// (repeated waypoints are skipped). Returns world_from_body sampled at t = i / frame_rate_hz
/// (body x forward, z up, on the floor). Throws std::invalid_argument for no waypoints or a
/// non-positive frame rate, OptionError for invalid options.
[[nodiscard]] Trajectory driveWaypoints(const std::vector<Eigen::Vector2d>& waypoints,
                                        const CoverageOptions& options, double frame_rate_hz);

}  // namespace voxmatch::sim
