#include "voxmatch/io/trajectory_io.hpp"

#include <cmath>

#include "test_util.hpp"
#include "voxmatch/core/transform.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

TEST(TumTrajectory, ReadsPosesInXyzwOrder) {
  TempDir dir;
  test::writeText(dir / "t.txt",
                  "# comment\n1.0 1 2 3 0 0 0.7071068 0.7071068\n2.0 4 5 6 0 0 0 1\n");
  const Trajectory t = readTumTrajectory(dir / "t.txt");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.timestamps()[0], 1.0);
  EXPECT_EQ(t.poses()[0].translation(), Eigen::Vector3d(1, 2, 3));
  // 90° about z maps body x to world y.
  EXPECT_NEAR(
      (t.poses()[0].rotation() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0,
      1e-6);
}

TEST(TumTrajectory, WriteThenReadRoundTrips) {
  TempDir dir;
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, -0.2, 0.9, 0.1).normalized();
  const Trajectory t({0.1, 0.2, 1.0 / 3.0},
                     {Eigen::Isometry3d::Identity(), makeRigid(q, Eigen::Vector3d(0.1, 1e-9, -7)),
                      makeRigid(q.conjugate(), Eigen::Vector3d(1, 2, 3))});
  writeTumTrajectory(dir / "t.txt", t);
  const Trajectory back = readTumTrajectory(dir / "t.txt");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back.timestamps(), t.timestamps());
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(back.poses()[i].isApprox(t.poses()[i], 1e-14));
    EXPECT_EQ(back.poses()[i].translation(), t.poses()[i].translation());
  }
}

TEST(TumTrajectory, RejectsBadLines) {
  TempDir dir;
  const auto expect = [&](const std::string& text, const std::string& where,
                          const std::string& what) {
    test::writeText(dir / "t.txt", text);
    EXPECT_DATA_ERROR((void)readTumTrajectory(dir / "t.txt"), "t.txt" + where, what);
  };
  expect("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n", ":2", "expected 8 fields");
  expect("0 0 0 0 0 0 0 1\n1 0 zero 0 0 0 0 1\n", ":2", "ty: malformed number (zero)");
  expect("0 0 0 nan 0 0 0 1\n", ":1", "tz: not finite (nan)");
  expect("0 0 0 0 0 0 0 1.2\n", ":1", "quaternion far from unit length (norm 1.2)");
  expect("1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n", ":2",
         "timestamp not after the previous one (0.5)");
  expect("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", ":2", "timestamp not after the previous one");
  expect("# only a comment\n", "", "no poses in trajectory");
  EXPECT_DATA_ERROR((void)readTumTrajectory(dir / "absent.txt"), "absent.txt", "file not found");
}

TEST(KittiPoses, ReadsRowMajorRt) {
  TempDir dir;
  test::writeText(dir / "p.txt",
                  "1 0 0 0 0 1 0 0 0 0 1 0\n"
                  "0 -1 0 1.5 1 0 0 -2 0 0 1 0.25\n");
  const auto poses = readKittiPoses(dir / "p.txt");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[1].translation(), Eigen::Vector3d(1.5, -2, 0.25));
  EXPECT_NEAR((poses[1].rotation() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
              0.0, 1e-12);
}

TEST(KittiPoses, RejectsBadLines) {
  TempDir dir;
  test::writeText(dir / "p.txt", "1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_DATA_ERROR((void)readKittiPoses(dir / "p.txt"), "p.txt:1", "expected 12 numbers");
  test::writeText(dir / "p.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_DATA_ERROR((void)readKittiPoses(dir / "p.txt"), "p.txt:2", "not a rotation");
  test::writeText(dir / "p.txt", "1 0 0 0 0 1 0 0 0 0 1 inf\n");
  EXPECT_DATA_ERROR((void)readKittiPoses(dir / "p.txt"), "p.txt:1", "not finite");
}

}  // namespace
}  // namespace voxmatch::io
