#include "voxmatch/core/transform.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace voxmatch {
namespace {

Eigen::Isometry3d randomRigid(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return makeRigid(q, Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

TEST(Transform, QuaternionIsReadInXyzwOrder) {
  // 90° about z: (x, y, z, w) = (0, 0, sin 45°, cos 45°).
  const auto q = quaternionFromXyzw(0, 0, std::sqrt(0.5), std::sqrt(0.5));
  ASSERT_TRUE(q);
  const Eigen::Vector3d rotated = *q * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((rotated - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
}

TEST(Transform, SmallNormDeviationsAreNormalisedLargeOnesRejected) {
  const auto q = quaternionFromXyzw(0, 0, 0, 1.0005);
  ASSERT_TRUE(q);
  EXPECT_NEAR(q->norm(), 1.0, 1e-15);
  EXPECT_FALSE(quaternionFromXyzw(0, 0, 0, 1.01));
  EXPECT_FALSE(quaternionFromXyzw(0, 0, 0, 0));
  EXPECT_FALSE(quaternionFromXyzw(0, 0, 0, std::nan("")));
}

TEST(Transform, HeadingIsTheAngleOfTheXAxisInTheFloorPlane) {
  for (const double yaw : {0.0, 0.7, -2.0, 3.0}) {
    const Eigen::Quaterniond turned(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    EXPECT_NEAR(headingOf(makeRigid(turned, {1, 2, 0})), yaw, 1e-12) << yaw;
    // Pitching about the body's own y axis tilts the x axis out of the plane but keeps its
    // direction in it.
    const Eigen::Quaterniond pitched = turned * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
    EXPECT_NEAR(headingOf(makeRigid(pitched, {0, 0, 0})), yaw, 1e-12) << yaw;
  }
}

TEST(Transform, InverseTimesTransformIsIdentity) {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Isometry3d a_from_b = randomRigid(rng);
    EXPECT_TRUE((a_from_b.inverse() * a_from_b).isApprox(Eigen::Isometry3d::Identity(), 1e-12));
  }
}

TEST(Transform, InterpolationHitsTheEndpoints) {
  std::mt19937 rng(2);
  const Eigen::Isometry3d a = randomRigid(rng);
  const Eigen::Isometry3d b = randomRigid(rng);
  EXPECT_TRUE(interpolateRigid(a, b, 0.0).isApprox(a, 1e-12));
  EXPECT_TRUE(interpolateRigid(a, b, 1.0).isApprox(b, 1e-12));
}

TEST(Transform, InterpolationIsLinearInTranslationAndUniformInAngle) {
  const Eigen::Isometry3d a = makeRigid(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0));
  const Eigen::Isometry3d b =
      makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                Eigen::Vector3d(2, -4, 6));
  const Eigen::Isometry3d mid = interpolateRigid(a, b, 0.25);
  EXPECT_NEAR((mid.translation() - Eigen::Vector3d(0.5, -1, 1.5)).norm(), 0.0, 1e-12);
  const Eigen::AngleAxisd aa(mid.rotation());
  EXPECT_NEAR(aa.angle(), M_PI / 8, 1e-12);
  EXPECT_NEAR(aa.axis().z(), 1.0, 1e-12);
}

TEST(Transform, SlerpTakesTheShortArc) {
  // 350° about x is −10°: halfway from the identity is −5°, not 175°.
  const Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  const double angle = 350.0 * M_PI / 180.0;
  const Eigen::Isometry3d b =
      makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX())),
                Eigen::Vector3d::Zero());
  EXPECT_NEAR(rotationAngleBetween(a, interpolateRigid(a, b, 0.5)), 5.0 * M_PI / 180.0, 1e-12);
}

TEST(Transform, RotationAngleBetweenIsSymmetric) {
  std::mt19937 rng(3);
  const Eigen::Isometry3d a = randomRigid(rng);
  const Eigen::Isometry3d b = randomRigid(rng);
  EXPECT_NEAR(rotationAngleBetween(a, b), rotationAngleBetween(b, a), 1e-12);
  EXPECT_NEAR(rotationAngleBetween(a, a), 0.0, 1e-7);
}

TEST(Transform, MatrixFormIsReorthonormalised) {
  Eigen::Matrix<double, 3, 4> rt;
  rt << 1.0001, 0, 0, 1, 0, 0.9999, 0.0001, 2, 0, 0, 1, 3;
  const Eigen::Isometry3d a_from_b = rigidFromMatrix3x4(rt);
  const Eigen::Matrix3d r = a_from_b.rotation();
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_EQ(a_from_b.translation(), Eigen::Vector3d(1, 2, 3));
}

}  // namespace
}  // namespace voxmatch
