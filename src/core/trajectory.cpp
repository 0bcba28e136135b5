#include "voxmatch/core/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "voxmatch/core/transform.hpp"

namespace voxmatch {

Trajectory::Trajectory(std::vector<double> timestamps_s,
                       std::vector<Eigen::Isometry3d> world_from_body)
    : timestamps_s_(std::move(timestamps_s)), world_from_body_(std::move(world_from_body)) {
  if (timestamps_s_.size() != world_from_body_.size()) {
    throw std::invalid_argument("Trajectory: timestamps and poses differ in length");
  }
  for (std::size_t i = 0; i < timestamps_s_.size(); ++i) {
    if (!std::isfinite(timestamps_s_[i])) {
      throw std::invalid_argument("Trajectory: timestamp is not finite");
    }
    if (i > 0 && !(timestamps_s_[i] > timestamps_s_[i - 1])) {
      throw std::invalid_argument("Trajectory: timestamps are not strictly increasing");
    }
  }
}

std::optional<Eigen::Isometry3d> Trajectory::poseAt(double t_s) const {
  if (empty() || !(t_s >= startTime() && t_s <= endTime())) return std::nullopt;
  const auto upper = std::lower_bound(timestamps_s_.begin(), timestamps_s_.end(), t_s);
  const auto i1 = static_cast<std::size_t>(upper - timestamps_s_.begin());
  if (timestamps_s_[i1] == t_s) return world_from_body_[i1];
  const std::size_t i0 = i1 - 1;
  const double alpha = (t_s - timestamps_s_[i0]) / (timestamps_s_[i1] - timestamps_s_[i0]);
  return interpolateRigid(world_from_body_[i0], world_from_body_[i1], alpha);
}

double Trajectory::pathLength() const {
  double length_m = 0.0;
  for (std::size_t i = 1; i < world_from_body_.size(); ++i) {
    length_m += (world_from_body_[i].translation() - world_from_body_[i - 1].translation()).norm();
  }
  return length_m;
}

}  // namespace voxmatch
