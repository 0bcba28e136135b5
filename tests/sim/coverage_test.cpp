#include "voxmatch/sim/coverage.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/sim/home.hpp"

namespace voxmatch::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kResolution = 0.05;
constexpr double kInflation = 0.19;  // the default robot radius 0.17 + clearance 0.02

OrientedBox box(double cx, double cy, double hx, double hy) {
  OrientedBox b;
  b.center_xy = Eigen::Vector2d(cx, cy);
  b.half_extent = Eigen::Vector2d(hx, hy);
  b.z_max = 1.0;
  return b;
}

void addRoom(Scene& s, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  s.rooms.push_back({static_cast<int>(s.rooms.size()), Eigen::AlignedBox2d(lo, hi)});
  s.bounds.extend(s.rooms.back().bounds);
}

void addOuterWalls(Scene& s) {
  const Eigen::Vector2d lo = s.bounds.min();
  const Eigen::Vector2d hi = s.bounds.max();
  const Eigen::Vector2d c[4] = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  for (int i = 0; i < 4; ++i) s.walls.push_back({c[i], c[(i + 1) % 4], 0.1});
}

// One 4 m × 4 m room with a 0.8 m × 0.8 m cabinet in the middle.
Scene roomWithObstacle() {
  Scene s;
  addRoom(s, {0, 0}, {4, 4});
  addOuterWalls(s);
  const OrientedBox cabinet = box(2, 2, 0.4, 0.4);
  s.furniture.push_back({FurnitureType::kCabinet, 0, cabinet, {cabinet}});
  return s;
}

// A 3 m and a 1.5 m room side by side, split by a wall at x = 3; with a doorway the wall has
// a 0.8 m gap at y in [0.6, 1.4].
Scene splitRooms(bool doorway) {
  Scene s;
  addRoom(s, {0, 0}, {3, 2});
  addRoom(s, {3, 0}, {4.5, 2});
  addOuterWalls(s);
  if (doorway) {
    s.walls.push_back({{3, 0}, {3, 0.6}, 0.1});
    s.walls.push_back({{3, 1.4}, {3, 2}, 0.1});
    s.doorways.push_back({{3, 1}, {0, 1}, 0.8});
  } else {
    s.walls.push_back({{3, 0}, {3, 2}, 0.1});
  }
  return s;
}

double polylineLength(const std::vector<Eigen::Vector2d>& p) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) length += (p[i + 1] - p[i]).norm();
  return length;
}

double distanceToPolyline(const Eigen::Vector2d& q, const std::vector<Eigen::Vector2d>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const Eigen::Vector2d d = p[i + 1] - p[i];
    const double t =
        d.squaredNorm() > 0 ? std::clamp((q - p[i]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (p[i] + t * d - q).norm());
  }
  if (p.size() == 1) best = (p[0] - q).norm();
  return best;
}

// What the robot must keep clear of, as OccupancyGrid documents it.
std::vector<OrientedBox> obstacles(const Scene& s) {
  std::vector<OrientedBox> out;
  for (const Wall& w : s.walls) out.push_back(w.box(s.wall_height_m));
  for (const Furniture& f : s.furniture) {
    if (!f.onLegs()) {
      out.push_back(f.extent);
      continue;
    }
    for (const OrientedBox& part : f.parts) {
      if (part.z_min == 0.0) out.push_back(part);
    }
  }
  for (const SceneObject& o : s.objects) {
    for (const OrientedBox& part : o.parts) out.push_back(part);
  }
  return out;
}

// ---------------------------------------------------------------- options

TEST(CoverageOptions, DefaultsAreValid) {
  EXPECT_NO_THROW(CoverageOptions{}.validate());
  CoverageOptions o;
  o.clearance_m = 0.0;
  EXPECT_NO_THROW(o.validate());
  o.wall_following = false;
  EXPECT_NO_THROW(o.validate());
}

TEST(CoverageOptions, RejectsNonPositiveAndOutOfRangeValues) {
  const auto rejected = [](auto set, const std::string& field) {
    CoverageOptions o;
    set(o);
    try {
      o.validate();
      ADD_FAILURE() << "validate() accepted a bad " << field;
    } catch (const OptionError& e) {
      EXPECT_EQ(e.option(), field) << e.what();
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rejected([](CoverageOptions& o) { o.robot_radius_m = 0.0; }, "robot_radius_m");
  rejected([](CoverageOptions& o) { o.robot_radius_m = -0.17; }, "robot_radius_m");
  rejected([](CoverageOptions& o) { o.robot_radius_m = 1.5; }, "robot_radius_m");
  rejected([](CoverageOptions& o) { o.lane_spacing_m = 0.0; }, "lane_spacing_m");
  rejected([](CoverageOptions& o) { o.lane_spacing_m = -0.35; }, "lane_spacing_m");
  rejected([](CoverageOptions& o) { o.speed_mps = 0.0; }, "speed_mps");
  rejected([nan](CoverageOptions& o) { o.speed_mps = nan; }, "speed_mps");
  rejected([](CoverageOptions& o) { o.speed_mps = 4.0; }, "speed_mps");
  rejected([](CoverageOptions& o) { o.turn_rate_radps = 0.0; }, "turn_rate_radps");
  rejected([](CoverageOptions& o) { o.turn_rate_radps = -1.0; }, "turn_rate_radps");
  rejected([](CoverageOptions& o) { o.grid_resolution_m = 0.0; }, "grid_resolution_m");
  rejected([](CoverageOptions& o) { o.grid_resolution_m = 0.3; }, "grid_resolution_m");
  rejected([](CoverageOptions& o) { o.clearance_m = -0.01; }, "clearance_m");
  rejected([](CoverageOptions& o) { o.clearance_m = 1.5; }, "clearance_m");
  rejected([nan](CoverageOptions& o) { o.clearance_m = nan; }, "clearance_m");
}

TEST(Coverage, PlanValidatesOptions) {
  CoverageOptions o;
  o.speed_mps = 0.0;
  EXPECT_THROW((void)planCoverage(roomWithObstacle(), o), OptionError);
}

// ---------------------------------------------------------------- OccupancyGrid

TEST(OccupancyGrid, ObstacleIsInflated) {
  const OccupancyGrid grid(roomWithObstacle(), kResolution, kInflation);
  EXPECT_DOUBLE_EQ(grid.resolution(), kResolution);
  // The cabinet covers [1.6, 2.4]²; free space starts 0.19 m from it.
  EXPECT_FALSE(grid.isFree({2, 2}));
  EXPECT_FALSE(grid.isFree({2.5, 2}));      // 0.1 m from its side
  EXPECT_FALSE(grid.isFree({2, 1.48}));     // 0.12 m below it
  EXPECT_FALSE(grid.isFree({2.46, 2.46}));  // 0.085 m off its corner
  EXPECT_TRUE(grid.isFree({2.71, 2}));      // 0.3 m from its side
  EXPECT_TRUE(grid.isFree({2.6, 2.6}));     // 0.28 m off its corner
  EXPECT_TRUE(grid.isFree({1, 1}));
  EXPECT_TRUE(grid.reachable({1, 1}));
  EXPECT_FALSE(grid.reachable({2, 2}));
}

TEST(OccupancyGrid, WallsAndOutsideAreBlocked) {
  const OccupancyGrid grid(roomWithObstacle(), kResolution, kInflation);
  EXPECT_FALSE(grid.isFree({0.1, 1}));  // 0.05 m from the wall's inner face
  EXPECT_FALSE(grid.isFree({1, 3.85}));
  EXPECT_TRUE(grid.isFree({0.31, 1}));  // 0.26 m from it
  EXPECT_TRUE(grid.isFree({1, 3.69}));
  EXPECT_FALSE(grid.isFree({-1, 1}));  // outside the home
  EXPECT_FALSE(grid.isFree({5, 5}));
  EXPECT_FALSE(grid.reachable({-1, 1}));
}

TEST(OccupancyGrid, SegmentFree) {
  const OccupancyGrid grid(roomWithObstacle(), kResolution, kInflation);
  EXPECT_FALSE(grid.segmentFree({1, 2}, {3, 2}));  // through the cabinet
  EXPECT_FALSE(grid.segmentFree({3, 2}, {1, 2}));
  EXPECT_FALSE(grid.segmentFree({1, 1}, {3, 3}));  // diagonally through it
  EXPECT_TRUE(grid.segmentFree({1, 1}, {3, 1}));   // below it
  EXPECT_TRUE(grid.segmentFree({1, 1}, {1, 3}));
  EXPECT_TRUE(grid.segmentFree({1, 1}, {1, 1}));
  EXPECT_FALSE(grid.segmentFree({1, 1}, {1, 4.5}));  // into the wall
}

TEST(OccupancyGrid, PathAroundObstacle) {
  const OccupancyGrid grid(roomWithObstacle(), kResolution, kInflation);
  const Eigen::Vector2d a(1, 2);
  const Eigen::Vector2d b(3, 2);
  const auto path = grid.path(a, b);
  ASSERT_TRUE(path.has_value());
  ASSERT_GE(path->size(), 3u);  // the straight way is blocked
  EXPECT_EQ(path->front(), a);
  EXPECT_EQ(path->back(), b);
  for (std::size_t i = 0; i + 1 < path->size(); ++i) {
    EXPECT_TRUE(grid.segmentFree((*path)[i], (*path)[i + 1])) << "segment " << i;
  }
  // Free cells keep their centres 0.19 m from the cabinet, so a path may pass as close as
  // 0.19 − half a cell diagonal ≈ 0.155 m: around [1.445, 2.555]² it is at least
  // 2 · √(0.445² + 0.555²) + 1.11 ≈ 2.53 m. The shortcut keeps it close to that.
  const double length = polylineLength(*path);
  EXPECT_GT(length, (b - a).norm());
  EXPECT_GT(length, 2.5);
  EXPECT_LT(length, 3.0);
}

TEST(OccupancyGrid, PathInSightIsStraight) {
  const OccupancyGrid grid(roomWithObstacle(), kResolution, kInflation);
  const auto path = grid.path({1, 1}, {3, 1});
  ASSERT_TRUE(path.has_value());
  ASSERT_EQ(path->size(), 2u);
  EXPECT_EQ(path->front(), Eigen::Vector2d(1, 1));
  EXPECT_EQ(path->back(), Eigen::Vector2d(3, 1));
}

TEST(OccupancyGrid, PathToBlockedPointIsNullopt) {
  const OccupancyGrid grid(roomWithObstacle(), kResolution, kInflation);
  EXPECT_FALSE(grid.path({1, 2}, {2, 2}));    // into the cabinet
  EXPECT_FALSE(grid.path({2, 2}, {1, 2}));    // out of it
  EXPECT_FALSE(grid.path({1, 2}, {2, 2.5}));  // within its inflation
  EXPECT_FALSE(grid.path({1, 2}, {6, 2}));    // outside the home
}

TEST(OccupancyGrid, NearestReachable) {
  const OccupancyGrid grid(roomWithObstacle(), kResolution, kInflation);
  // Everything within 0.59 m (+ half a cell diagonal) of the cabinet's centre along its
  // axes is blocked.
  const double blocked = 0.59 + 0.5 * std::sqrt(2.0) * kResolution;
  EXPECT_FALSE(grid.nearestReachable({2, 2}, 0.3));
  const auto near = grid.nearestReachable({2, 2}, 1.0);
  ASSERT_TRUE(near.has_value());
  EXPECT_TRUE(grid.reachable(*near));
  EXPECT_LE((*near - Eigen::Vector2d(2, 2)).norm(), 1.0);
  EXPECT_GE((*near - Eigen::Vector2d(2, 2)).norm(), blocked - kResolution);
  EXPECT_LE((*near - Eigen::Vector2d(2, 2)).norm(), blocked + std::sqrt(2.0) * kResolution);
  // A reachable point is its own nearest, up to the cell centre.
  const auto self = grid.nearestReachable({1.01, 1.01}, 0.5);
  ASSERT_TRUE(self.has_value());
  EXPECT_LE((*self - Eigen::Vector2d(1.01, 1.01)).norm(), kResolution);
}

TEST(OccupancyGrid, ClosedOffRoomIsNotReachable) {
  const Scene s = splitRooms(false);
  const OccupancyGrid grid(s, kResolution, kInflation);
  EXPECT_TRUE(grid.reachable({1, 1}));  // the larger room holds the main free region
  EXPECT_TRUE(grid.isFree({4, 1}));
  EXPECT_FALSE(grid.reachable({4, 1}));
  EXPECT_FALSE(grid.path({1, 1}, {4, 1}));
  EXPECT_FALSE(grid.path({4, 1}, {1, 1}));
  EXPECT_FALSE(grid.nearestReachable({4, 1}, 0.3));
  // Within the closed-off room a path still exists.
  EXPECT_TRUE(grid.path({3.5, 0.5}, {4, 1.5}));
}

TEST(OccupancyGrid, DoorwayJoinsRooms) {
  const Scene s = splitRooms(true);
  const OccupancyGrid grid(s, kResolution, kInflation);
  EXPECT_TRUE(grid.reachable({1, 1}));
  EXPECT_TRUE(grid.reachable({4, 1}));
  const auto path = grid.path({1, 0.4}, {4, 1.5});
  ASSERT_TRUE(path.has_value());
  for (std::size_t i = 0; i + 1 < path->size(); ++i) {
    const Eigen::Vector2d& p = (*path)[i];
    const Eigen::Vector2d& q = (*path)[i + 1];
    EXPECT_TRUE(grid.segmentFree(p, q));
    if ((p.x() - 3) * (q.x() - 3) < 0) {  // crosses the wall's line: through the gap
      const double y = p.y() + (q.y() - p.y()) * (3 - p.x()) / (q.x() - p.x());
      EXPECT_GT(y, 0.6);
      EXPECT_LT(y, 1.4);
    }
  }
}

// ---------------------------------------------------------------- planCoverage

TEST(Coverage, PlanOnHandBuiltRoom) {
  const Scene s = roomWithObstacle();
  const CoverageOptions o;
  const auto waypoints = planCoverage(s, o);
  ASSERT_GE(waypoints.size(), 10u);
  const OccupancyGrid grid(s, o.grid_resolution_m, o.robot_radius_m + o.clearance_m);
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    EXPECT_TRUE(grid.reachable(waypoints[i])) << i;
    if (i + 1 < waypoints.size()) {
      EXPECT_TRUE(grid.segmentFree(waypoints[i], waypoints[i + 1])) << i;
      EXPECT_GT((waypoints[i + 1] - waypoints[i]).norm(), 1e-6) << i;  // no repeated points
    }
  }
  // Lanes 0.35 m apart leave no reachable point farther than that from the path.
  for (double x = 0.05; x < 4.0; x += 0.1) {
    for (double y = 0.05; y < 4.0; y += 0.1) {
      if (!grid.reachable({x, y})) continue;
      EXPECT_LE(distanceToPolyline({x, y}, waypoints), o.lane_spacing_m) << x << ", " << y;
    }
  }
}

TEST(Coverage, WallFollowingAddsALoop) {
  const Scene s = roomWithObstacle();
  CoverageOptions with;
  CoverageOptions without;
  without.wall_following = false;
  const double a = polylineLength(planCoverage(s, with));
  const double b = polylineLength(planCoverage(s, without));
  // The loop along the walls is about the perimeter of the free room, 4 · 3.5 m.
  EXPECT_GT(a, b + 10.0);
}

TEST(Coverage, PlanSkipsClosedOffRoom) {
  const Scene s = splitRooms(false);
  const auto waypoints = planCoverage(s, CoverageOptions{});
  ASSERT_FALSE(waypoints.empty());
  for (const auto& p : waypoints) EXPECT_LT(p.x(), 3.0);
}

TEST(Coverage, PlanThrowsWithoutFreeFloor) {
  Scene s;
  addRoom(s, {0, 0}, {0.4, 0.4});  // narrower than the robot
  addOuterWalls(s);
  EXPECT_THROW((void)planCoverage(s, CoverageOptions{}), std::runtime_error);
}

// ---------------------------------------------------------------- driveWaypoints

TEST(Drive, HandCase) {
  CoverageOptions o;
  o.speed_mps = 0.5;
  o.turn_rate_radps = 1.0;
  // 2 s east, a quarter turn left (π/2 s), 2 s north.
  const Trajectory t = driveWaypoints({{0, 0}, {1, 0}, {1, 1}}, o, 10.0);
  const double total = 4.0 + kPi / 2;
  ASSERT_EQ(t.size(), static_cast<std::size_t>(std::floor(total * 10.0)) + 1);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_DOUBLE_EQ(t.timestamps()[i], static_cast<double>(i) / 10.0);
  }
  const auto& p = t.poses();
  EXPECT_NEAR((p[0].translation() - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(headingOf(p[0]), 0.0, 1e-12);
  EXPECT_NEAR((p[10].translation() - Eigen::Vector3d(0.5, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(headingOf(p[10]), 0.0, 1e-12);
  // t = 2.5 s: half a second into the turn, at the corner.
  EXPECT_NEAR((p[25].translation() - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(headingOf(p[25]), 0.5, 1e-12);
  // t = 5.5 s: on the last leg, facing north.
  const double y = 0.5 * (5.5 - 2.0 - kPi / 2);
  EXPECT_NEAR((p.back().translation() - Eigen::Vector3d(1, y, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(headingOf(p.back()), kPi / 2, 1e-12);
  // Body x is forward.
  EXPECT_NEAR((p[10].rotation() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 0,
              1e-12);
}

TEST(Drive, TurnsTheShortWay) {
  CoverageOptions o;
  o.speed_mps = 1.0;
  o.turn_rate_radps = 1.0;
  // East, then south-east: a 45° turn to the right, not 315° to the left.
  const Trajectory t = driveWaypoints({{0, 0}, {1, 0}, {2, -1}}, o, 100.0);
  // 1 s, a 45° right turn (π/4 s), √2 s.
  EXPECT_NEAR(t.endTime(), std::floor((1.0 + kPi / 4 + std::sqrt(2.0)) * 100.0) / 100.0, 1e-12);
  EXPECT_NEAR(headingOf(t.poses().back()), -kPi / 4, 1e-9);
  // The yaw never leaves [−π/4, 0].
  for (const auto& pose : t.poses()) {
    EXPECT_LE(headingOf(pose), 1e-12);
    EXPECT_GE(headingOf(pose), -kPi / 4 - 1e-12);
  }
}

TEST(Drive, SingleWaypointStandsStill) {
  const Trajectory t = driveWaypoints({{1.5, -2}}, CoverageOptions{}, 10.0);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t.startTime(), 0.0);
  EXPECT_NEAR((t.poses()[0].translation() - Eigen::Vector3d(1.5, -2, 0)).norm(), 0.0, 1e-12);
}

// ---------------------------------------------------------------- on generated homes

void checkCoverageOnHome(std::uint64_t seed) {
  HomeOptions home;
  home.min_rooms = 1;
  home.max_rooms = 3;
  Rng rng = Rng::forStream(seed, 0);
  const Scene s = generateHome(home, rng);
  const CoverageOptions o;
  const double frame_rate_hz = 10.0;
  const auto waypoints = planCoverage(s, o);
  const Trajectory t = driveWaypoints(waypoints, o, frame_rate_hz);
  ASSERT_GT(t.size(), 10u);

  const double inflation = o.robot_radius_m + o.clearance_m;
  const OccupancyGrid grid(s, o.grid_resolution_m, inflation);
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    ASSERT_TRUE(grid.segmentFree(waypoints[i], waypoints[i + 1])) << "waypoint " << i;
  }

  // The centre stays in free cells, every point of which keeps the full inflation.
  const double min_clearance = inflation - 1e-9;
  const auto blocks = obstacles(s);
  double closest = std::numeric_limits<double>::infinity();
  std::vector<bool> visited(s.rooms.size(), false);
  const double max_step = o.speed_mps / frame_rate_hz + 1e-9;
  const double max_turn = o.turn_rate_radps / frame_rate_hz + 1e-9;
  const auto& poses = t.poses();
  EXPECT_NEAR((poses.front().translation().head<2>() - waypoints.front()).norm(), 0.0, 1e-12);
  EXPECT_LE((poses.back().translation().head<2>() - waypoints.back()).norm(), max_step);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Isometry3d& pose = poses[i];
    EXPECT_DOUBLE_EQ(t.timestamps()[i], static_cast<double>(i) / frame_rate_hz);
    // Planar: on the floor, turned about z only.
    EXPECT_EQ(pose.translation().z(), 0.0);
    EXPECT_NEAR((pose.rotation() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0,
                1e-12);
    const Eigen::Vector2d p = pose.translation().head<2>();
    for (const OrientedBox& b : blocks) closest = std::min(closest, b.distanceXY(p));
    const int room = s.roomAt(p);
    ASSERT_GE(room, 0) << "pose " << i << " outside the home";
    visited[static_cast<std::size_t>(room)] = true;
    if (i + 1 < poses.size()) {
      const Eigen::Isometry3d& next = poses[i + 1];
      EXPECT_LE((next.translation() - pose.translation()).norm(), max_step) << "pose " << i;
      const Eigen::AngleAxisd turn(pose.rotation().transpose() * next.rotation());
      EXPECT_LE(std::abs(turn.angle()), max_turn) << "pose " << i;
    }
  }
  EXPECT_GE(closest, min_clearance);
  for (std::size_t r = 0; r < visited.size(); ++r) EXPECT_TRUE(visited[r]) << "room " << r;

  // Sampling cuts corners only where a turn falls between two frames.
  EXPECT_LE(t.pathLength(), polylineLength(waypoints) + 1e-6);
  EXPECT_GE(t.pathLength(), 0.95 * polylineLength(waypoints));
}

// A cluttered home whose path once came 0.163 m from a shoe (inside the 0.17 m robot radius)
// when free cells were judged by their centres alone.
TEST(Coverage, TrajectoryKeepsRobotRadiusFromObstacles) {
  HomeOptions home;
  home.min_rooms = 1;
  home.max_rooms = 3;
  home.clutter = ClutterLevel::kCluttered;
  Rng rng = Rng::forStream(30, 0);
  const Scene s = generateHome(home, rng);
  const CoverageOptions o;
  const Trajectory t = driveWaypoints(planCoverage(s, o), o, 10.0);
  const auto blocks = obstacles(s);
  double closest = std::numeric_limits<double>::infinity();
  for (const auto& pose : t.poses()) {
    for (const OrientedBox& b : blocks) {
      closest = std::min(closest, b.distanceXY(pose.translation().head<2>()));
    }
  }
  EXPECT_GE(closest, o.robot_radius_m + o.clearance_m - 1e-9);
}

TEST(Coverage, TrajectoryOnGeneratedHomesIsSafeSmoothAndVisitsEveryRoom) {
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    checkCoverageOnHome(seed);
  }
}

}  // namespace
}  // namespace voxmatch::sim
