#include "voxmatch/core/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "voxmatch/core/transform.hpp"

namespace voxmatch {
namespace {

Trajectory straightTurn() {
  // 0 s at the origin, 1 s at x = 2 turned 90° left, 3 s at (2, 2).
  const Eigen::Quaterniond left(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  return Trajectory({0.0, 1.0, 3.0},
                    {Eigen::Isometry3d::Identity(), makeRigid(left, Eigen::Vector3d(2, 0, 0)),
                     makeRigid(left, Eigen::Vector3d(2, 2, 0))});
}

TEST(Trajectory, ExactAtSamples) {
  const Trajectory t = straightTurn();
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_TRUE(t.poseAt(t.timestamps()[i])->isApprox(t.poses()[i], 1e-12));
  }
}

TEST(Trajectory, InterpolatesBetweenNeighbours) {
  const Trajectory t = straightTurn();
  const auto half = t.poseAt(0.5);
  ASSERT_TRUE(half);
  EXPECT_NEAR((half->translation() - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(half->rotation()).angle(), M_PI / 4, 1e-12);
  const auto later = t.poseAt(2.5);
  ASSERT_TRUE(later);
  EXPECT_NEAR((later->translation() - Eigen::Vector3d(2, 1.5, 0)).norm(), 0.0, 1e-12);
}

TEST(Trajectory, NoExtrapolationOutsideTheSpan) {
  const Trajectory t = straightTurn();
  EXPECT_FALSE(t.poseAt(-0.001));
  EXPECT_FALSE(t.poseAt(3.0001));
  EXPECT_FALSE(t.poseAt(std::nan("")));
  EXPECT_FALSE(Trajectory().poseAt(0.0));
}

TEST(Trajectory, PathLengthSumsSegments) { EXPECT_DOUBLE_EQ(straightTurn().pathLength(), 4.0); }

TEST(Trajectory, RejectsBrokenInvariants) {
  const Eigen::Isometry3d i = Eigen::Isometry3d::Identity();
  EXPECT_THROW(Trajectory({0.0, 0.0}, {i, i}), std::invalid_argument);
  EXPECT_THROW(Trajectory({1.0, 0.0}, {i, i}), std::invalid_argument);
  EXPECT_THROW(Trajectory({0.0}, {i, i}), std::invalid_argument);
  EXPECT_THROW(Trajectory({INFINITY}, {i}), std::invalid_argument);
}

}  // namespace
}  // namespace voxmatch
