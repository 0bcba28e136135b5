#pragma once
// A time-stamped sequence of body poses `world_from_body`, with interpolation.

#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace voxmatch {

class Trajectory {
 public:
  Trajectory() = default;

  /// Throws std::invalid_argument unless the two vectors have the same length and the
  /// timestamps (seconds) are finite and strictly increasing.
  Trajectory(std::vector<double> timestamps_s, std::vector<Eigen::Isometry3d> world_from_body);

  [[nodiscard]] std::size_t size() const { return timestamps_s_.size(); }
  [[nodiscard]] bool empty() const { return timestamps_s_.empty(); }
  [[nodiscard]] const std::vector<double>& timestamps() const { return timestamps_s_; }
  [[nodiscard]] const std::vector<Eigen::Isometry3d>& poses() const { return world_from_body_; }

  /// First and last timestamp; the trajectory must not be empty.
  [[nodiscard]] double startTime() const { return timestamps_s_.front(); }
  [[nodiscard]] double endTime() const { return timestamps_s_.back(); }

  /// world_from_body at time t (seconds): exact at samples, linear translation and slerp
  /// rotation between the two neighbouring samples. std::nullopt when t lies outside
  /// [startTime(), endTime()] (no extrapolation) or the trajectory is empty. O(log n).
  [[nodiscard]] std::optional<Eigen::Isometry3d> poseAt(double t_s) const;

  /// Sum of the distances between consecutive sample positions, metres.
  [[nodiscard]] double pathLength() const;

 private:
  std::vector<double> timestamps_s_;
  std::vector<Eigen::Isometry3d> world_from_body_;
};

}  // namespace voxmatch
