#include "voxmatch/sim/pose_noise.hpp"

#include <cmath>
#include <numbers>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

Eigen::Isometry3d planar(double x, double y, double yaw) {
  return makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(x, y, 0.0));
}

}  // namespace

void PoseNoiseOptions::validate() const {
  const auto check = [](double v, double max, const char* name) {
    if (!std::isfinite(v) || v < 0.0 || v > max) {
      throw OptionError(name, "must be in [0, " + io::formatDouble(max) + "]", io::formatDouble(v));
    }
  };
  check(drift_fraction, 0.5, "drift_fraction");
  check(jitter_position_m, 0.5, "jitter_position_m");
  check(jitter_yaw_deg, 20.0, "jitter_yaw_deg");
  check(jitter_tilt_deg, 20.0, "jitter_tilt_deg");
}

Trajectory addPoseNoise(const Trajectory& truth, const PoseNoiseOptions& o, Rng& rng) {
  o.validate();
  const double f = o.drift_fraction;
  const double scale_error = rng.normal(0.0, 0.7 * f);
  const double gyro_error = rng.normal(0.0, f / 3.0);
  const double heading_walk = 0.6 * f;
  const double position_walk = 0.2 * f;
  std::vector<Eigen::Isometry3d> logged;
  logged.reserve(truth.size());
  // The drifting estimate, kept planar: x, y, yaw.
  double x = 0, y = 0, yaw = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Eigen::Isometry3d& pose = truth.poses()[i];
    if (i == 0) {
      x = pose.translation().x();
      y = pose.translation().y();
      yaw = headingOf(pose);
    } else {
      const Eigen::Isometry3d& prev = truth.poses()[i - 1];
      // True motion in the previous body frame.
      const Eigen::Isometry3d delta = prev.inverse() * pose;
      const double ds = delta.translation().head<2>().norm();
      const double dyaw = headingOf(delta);
      const double dx = (1.0 + scale_error) * delta.translation().x() +
                        rng.normal(0.0, position_walk * std::sqrt(ds));
      const double dy = (1.0 + scale_error) * delta.translation().y() +
                        rng.normal(0.0, position_walk * std::sqrt(ds));
      const double dtheta =
          (1.0 + gyro_error) * dyaw + rng.normal(0.0, heading_walk * std::sqrt(ds));
      x += std::cos(yaw) * dx - std::sin(yaw) * dy;
      y += std::sin(yaw) * dx + std::cos(yaw) * dy;
      yaw += dtheta;
    }
    // Per-frame jitter on top of the drifting estimate.
    const Eigen::Quaterniond tilt =
        Eigen::Quaterniond(Eigen::AngleAxisd(rng.normal(0, o.jitter_tilt_deg * kDegToRad),
                                             Eigen::Vector3d::UnitX())) *
        Eigen::Quaterniond(Eigen::AngleAxisd(rng.normal(0, o.jitter_tilt_deg * kDegToRad),
                                             Eigen::Vector3d::UnitY()));
    Eigen::Isometry3d jitter =
        makeRigid(tilt, Eigen::Vector3d(rng.normal(0, o.jitter_position_m),
                                        rng.normal(0, o.jitter_position_m),
                                        rng.normal(0, o.jitter_position_m / 3)));
    const Eigen::Isometry3d estimate =
        planar(x, y, yaw + rng.normal(0, o.jitter_yaw_deg * kDegToRad)) * jitter;
    logged.push_back(estimate);
  }
  return {truth.timestamps(), std::move(logged)};
}

}  // namespace voxmatch::sim
