#include "voxmatch/sim/pose_noise.hpp"

#include <algorithm>
#include <cmath>

#include "test_util.hpp"
#include "voxmatch/core/transform.hpp"

namespace voxmatch::sim {
namespace {

// A planar lawn-mower path: 10 lanes of 8 m, 0.5 m apart, sampled every 3 cm.
Trajectory lanes() {
  std::vector<double> t;
  std::vector<Eigen::Isometry3d> poses;
  double time = 0.0;
  for (int lane = 0; lane < 10; ++lane) {
    const double yaw = lane % 2 == 0 ? 0.0 : M_PI;
    for (int i = 0; i <= 266; ++i) {
      const double s = i * 0.03;
      const double x = lane % 2 == 0 ? s : 8.0 - s;
      poses.push_back(
          makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                    Eigen::Vector3d(x, 0.5 * lane, 0)));
      t.push_back(time);
      time += 0.1;
    }
  }
  return {t, poses};
}

TEST(PoseNoise, ZeroNoiseGivesBackThePlanarTruth) {
  PoseNoiseOptions none;
  none.drift_fraction = 0;
  none.jitter_position_m = 0;
  none.jitter_yaw_deg = 0;
  none.jitter_tilt_deg = 0;
  const Trajectory truth = lanes();
  Rng rng(1);
  const Trajectory logged = addPoseNoise(truth, none, rng);
  ASSERT_EQ(logged.size(), truth.size());
  EXPECT_EQ(logged.timestamps(), truth.timestamps());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_TRUE(logged.poses()[i].isApprox(truth.poses()[i], 1e-9)) << i;
  }
}

TEST(PoseNoise, DriftGrowsToAFewPercentOfTheDistance) {
  const Trajectory truth = lanes();
  const double length = truth.pathLength();
  PoseNoiseOptions o;  // 1.5 % drift by default
  std::vector<double> final_error;
  for (std::uint64_t seed = 1; seed <= 15; ++seed) {
    Rng rng(seed);
    const Trajectory logged = addPoseNoise(truth, o, rng);
    final_error.push_back(
        (logged.poses().back().translation() - truth.poses().back().translation()).norm() / length);
  }
  std::sort(final_error.begin(), final_error.end());
  const double median = final_error[final_error.size() / 2];
  EXPECT_GT(median, 0.002);
  EXPECT_LT(median, 0.03);
}

TEST(PoseNoise, JitterDoesNotAccumulate) {
  PoseNoiseOptions o;
  o.drift_fraction = 0;
  o.jitter_position_m = 0.01;
  const Trajectory truth = lanes();
  Rng rng(3);
  const Trajectory logged = addPoseNoise(truth, o, rng);
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    sum_sq +=
        (logged.poses()[i].translation() - truth.poses()[i].translation()).head<2>().squaredNorm();
  }
  // Two axes of σ = 1 cm each: RMS ≈ 1.41 cm, whatever the path length.
  EXPECT_NEAR(std::sqrt(sum_sq / static_cast<double>(truth.size())), 0.01 * std::sqrt(2.0), 0.001);
  EXPECT_LT((logged.poses().back().translation() - truth.poses().back().translation()).norm(),
            0.06);
}

TEST(PoseNoise, SameSeedSameTrajectory) {
  const Trajectory truth = lanes();
  Rng a(9), b(9);
  const Trajectory la = addPoseNoise(truth, {}, a);
  const Trajectory lb = addPoseNoise(truth, {}, b);
  for (std::size_t i = 0; i < truth.size(); i += 97) {
    EXPECT_EQ(la.poses()[i].matrix(), lb.poses()[i].matrix());
  }
}

TEST(PoseNoise, ValidateRejectsBadValues) {
  PoseNoiseOptions o;
  o.drift_fraction = -0.1;
  EXPECT_THROW(o.validate(), OptionError);
  o = PoseNoiseOptions();
  o.jitter_yaw_deg = 45;
  EXPECT_THROW(o.validate(), OptionError);
  o = PoseNoiseOptions();
  o.jitter_position_m = std::nan("");
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace voxmatch::sim
