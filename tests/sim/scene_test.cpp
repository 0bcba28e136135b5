#include "voxmatch/sim/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>

namespace voxmatch::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kEps = 1e-12;

OrientedBox box(double cx, double cy, double yaw, double hx, double hy, double z_min = 0.0,
                double z_max = 1.0) {
  OrientedBox b;
  b.center_xy = Eigen::Vector2d(cx, cy);
  b.yaw = yaw;
  b.half_extent = Eigen::Vector2d(hx, hy);
  b.z_min = z_min;
  b.z_max = z_max;
  return b;
}

double signedArea(const std::array<Eigen::Vector2d, 4>& p) {
  double twice = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % 4];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

// ---------------------------------------------------------------- OrientedBox

TEST(OrientedBox, FootprintHandCase) {
  // Centre (1, 2), turned 90°: its length (half 2) runs along world y, its width (half 1)
  // along world x.
  const auto corners = box(1, 2, kPi / 2, 2, 1).footprint();
  const Eigen::Vector2d expected[4] = {{2, 0}, {2, 4}, {0, 4}, {0, 0}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR((corners[i] - expected[i]).norm(), 0.0, kEps) << "corner " << i;
  }
  EXPECT_NEAR(signedArea(corners), 8.0, kEps);  // counter-clockwise, area 4 · 2 · 1
}

TEST(OrientedBox, FootprintIsCounterClockwiseForAnyYaw) {
  for (const double yaw : {-3.0, -1.0, 0.0, 0.3, 2.0, 5.0}) {
    const auto corners = box(-1, 0.5, yaw, 0.7, 0.2).footprint();
    EXPECT_NEAR(signedArea(corners), 4 * 0.7 * 0.2, 1e-12) << "yaw " << yaw;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& c : corners) mean += 0.25 * c;
    EXPECT_NEAR((mean - Eigen::Vector2d(-1, 0.5)).norm(), 0.0, kEps);
  }
}

TEST(OrientedBox, ToLocalHandCase) {
  const OrientedBox b = box(1, 2, kPi / 2, 2, 1);
  // World +y is the box's +x; world +x is the box's −y.
  EXPECT_NEAR((b.toLocal({1, 5}) - Eigen::Vector2d(3, 0)).norm(), 0.0, kEps);
  EXPECT_NEAR((b.toLocal({3, 2}) - Eigen::Vector2d(0, -2)).norm(), 0.0, kEps);
  EXPECT_NEAR(b.toLocal({1, 2}).norm(), 0.0, kEps);
  // Corners map to (±hx, ±hy).
  for (const auto& c : b.footprint()) {
    const Eigen::Vector2d local = b.toLocal(c);
    EXPECT_NEAR(std::abs(local.x()), 2.0, kEps);
    EXPECT_NEAR(std::abs(local.y()), 1.0, kEps);
  }
}

TEST(OrientedBox, DistanceXYHandCases) {
  const OrientedBox b = box(1, 2, kPi / 2, 2, 1);  // covers x in [0, 2], y in [0, 4]
  EXPECT_EQ(b.distanceXY({1, 2}), 0.0);
  EXPECT_EQ(b.distanceXY({0.5, 3.5}), 0.0);
  EXPECT_NEAR(b.distanceXY({1, 5}), 1.0, kEps);             // beyond the end, along its length
  EXPECT_NEAR(b.distanceXY({-0.5, 2}), 0.5, kEps);          // beside it, along its width
  EXPECT_NEAR(b.distanceXY({3, 5}), std::sqrt(2.0), kEps);  // off a corner, diagonally
  EXPECT_NEAR(b.distanceXY({-3, -4}), 5.0, kEps);           // 3-4-5 off the corner (0, 0)
  EXPECT_NEAR(b.distanceXY({2, 1}), 0.0, kEps);             // on the boundary
}

TEST(OrientedBox, RadiusXYIsCornerDistance) {
  const OrientedBox b = box(3, -1, 0.4, 3, 4);
  EXPECT_DOUBLE_EQ(b.radiusXY(), 5.0);
  for (const auto& c : b.footprint()) EXPECT_NEAR((c - b.center_xy).norm(), 5.0, 1e-12);
}

TEST(OrientedBox, IntersectRayAlongXHitsFrontFace) {
  const OrientedBox b = box(2, 0, 0, 0.5, 0.5, 0, 1);  // x in [1.5, 2.5]
  const auto t = b.intersect({0, 0, 0.5}, {1, 0, 0}, 10.0);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 1.5, kEps);
  // t is in units of the direction vector.
  const auto t2 = b.intersect({0, 0, 0.5}, {2, 0, 0}, 10.0);
  ASSERT_TRUE(t2.has_value());
  EXPECT_NEAR(*t2, 0.75, kEps);
  // Coming from the other side, the far face is hit first.
  const auto t3 = b.intersect({5, 0.2, 0.5}, {-1, 0, 0}, 10.0);
  ASSERT_TRUE(t3.has_value());
  EXPECT_NEAR(*t3, 2.5, kEps);
}

TEST(OrientedBox, IntersectSlantedRayHandCase) {
  const OrientedBox b = box(2, 0, 0, 0.5, 0.5, 0, 1);
  // x = t, z = 2 − t: it crosses the top plane z = 1 at t = 1 while still in front of the
  // box (x = 1 < 1.5), and enters through the front face x = 1.5 at t = 1.5 (z = 0.5).
  const auto t = b.intersect({0, 0, 2}, {1, 0, -1}, 10.0);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 1.5, kEps);
  // Straight down from above: the top face at z = 1.
  const auto down = b.intersect({2, 0, 3}, {0, 0, -1}, 10.0);
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(*down, 2.0, kEps);
}

TEST(OrientedBox, IntersectMisses) {
  const OrientedBox b = box(2, 0, 0, 0.5, 0.5, 0, 1);
  EXPECT_FALSE(b.intersect({0, 0, 1.5}, {1, 0, 0}, 10.0));    // passes above the box
  EXPECT_FALSE(b.intersect({0, 0.8, 0.5}, {1, 0, 0}, 10.0));  // passes beside it
  EXPECT_FALSE(b.intersect({4, 0, 0.5}, {1, 0, 0}, 10.0));    // box behind the origin
  EXPECT_FALSE(b.intersect({0, 0, 0.5}, {0, 1, 0}, 10.0));    // parallel, never enters
}

TEST(OrientedBox, IntersectFromInsideIsNullopt) {
  const OrientedBox b = box(2, 0, 0, 0.5, 0.5, 0, 1);
  EXPECT_FALSE(b.intersect({2, 0, 0.5}, {1, 0, 0}, 10.0));
  EXPECT_FALSE(b.intersect({1.6, 0.1, 0.2}, {-1, 0, 0}, 10.0));
}

TEST(OrientedBox, IntersectRespectsTMax) {
  const OrientedBox b = box(2, 0, 0, 0.5, 0.5, 0, 1);
  EXPECT_FALSE(b.intersect({0, 0, 0.5}, {1, 0, 0}, 1.0));
  EXPECT_FALSE(b.intersect({0, 0, 0.5}, {1, 0, 0}, 1.49));
  EXPECT_TRUE(b.intersect({0, 0, 0.5}, {1, 0, 0}, 1.51));
}

TEST(OrientedBox, IntersectRotatedBox) {
  // A unit-half square turned 45°: its corner points at the origin, at x = 2 − √2 · 0.5.
  const OrientedBox b = box(2, 0, kPi / 4, 0.5, 0.5, 0, 1);
  const auto t = b.intersect({0, 0, 0.5}, {1, 0, 0}, 10.0);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 2.0 - 0.5 * std::sqrt(2.0), 1e-12);
  // The turned square is |x − 2| + |y| ≤ √2 · 0.5: a ray at y = 0.6 enters its slanted face
  // at x = 2 − (√2 · 0.5 − 0.6).
  const auto t2 = b.intersect({0, 0.6, 0.5}, {1, 0, 0}, 10.0);
  ASSERT_TRUE(t2.has_value());
  EXPECT_NEAR(*t2, 2.0 - (0.5 * std::sqrt(2.0) - 0.6), 1e-12);
  // At y = 0.72 it misses, though it would hit the unturned box.
  EXPECT_FALSE(b.intersect({0, 0.72, 0.5}, {1, 0, 0}, 10.0));
  EXPECT_TRUE(box(2, 0, 0, 0.5, 0.75, 0, 1).intersect({0, 0.72, 0.5}, {1, 0, 0}, 10.0));
}

TEST(OrientedBox, IntersectPointLiesOnBoxSurface) {
  const OrientedBox b = box(-1, 3, 0.7, 0.8, 0.3, 0.1, 0.9);
  const Eigen::Vector3d origin(2, -1, 0.6);
  const Eigen::Vector3d direction = Eigen::Vector3d(-1, 3, 0.6) - origin;
  const auto t = b.intersect(origin, direction, 10.0);
  ASSERT_TRUE(t.has_value());
  const Eigen::Vector3d hit = origin + *t * direction;
  EXPECT_NEAR(b.distanceXY(hit.head<2>()), 0.0, 1e-9);
  const Eigen::Vector2d local = b.toLocal(hit.head<2>());
  // On the surface: on one face of the footprint (z stays inside).
  const double on_face = std::max(std::abs(local.x()) - 0.8, std::abs(local.y()) - 0.3);
  EXPECT_NEAR(on_face, 0.0, 1e-9);
  EXPECT_GE(hit.z(), 0.1);
  EXPECT_LE(hit.z(), 0.9);
}

// ---------------------------------------------------------------- footprintsOverlap

TEST(Footprints, TouchingBoxesOverlap) {
  EXPECT_TRUE(footprintsOverlap(box(0, 0, 0, 1, 1), box(2, 0, 0, 1, 1), 0.0));
}

TEST(Footprints, SeparatedBoxesDoNotOverlap) {
  EXPECT_FALSE(footprintsOverlap(box(0, 0, 0, 1, 1), box(2.1, 0, 0, 1, 1), 0.0));
  EXPECT_FALSE(footprintsOverlap(box(0, 0, 0, 1, 1), box(0, -2.1, 0, 1, 1), 0.0));
}

TEST(Footprints, OverlappingBoxesOverlapSymmetrically) {
  const OrientedBox a = box(0, 0, 0, 1, 1);
  const OrientedBox b = box(1.5, 0.5, 0.3, 1, 0.2);
  EXPECT_TRUE(footprintsOverlap(a, b, 0.0));
  EXPECT_TRUE(footprintsOverlap(b, a, 0.0));
  // A box inside another.
  EXPECT_TRUE(footprintsOverlap(a, box(0.1, 0.1, 1.0, 0.2, 0.1), 0.0));
}

TEST(Footprints, MarginGrowsBothBoxes) {
  // A gap of 0.1 m: each grown by 0.06 they overlap, by 0.04 they do not.
  const OrientedBox a = box(0, 0, 0, 1, 1);
  const OrientedBox b = box(2.1, 0, 0, 1, 1);
  EXPECT_TRUE(footprintsOverlap(a, b, 0.06));
  EXPECT_FALSE(footprintsOverlap(a, b, 0.04));
}

TEST(Footprints, Rotated45Degrees) {
  const OrientedBox a = box(0, 0, 0, 1, 1);
  // A diamond whose left corner reaches x = 2.3 − √2 ≈ 0.886 < 1: overlaps, though the same
  // box unturned would not.
  EXPECT_TRUE(footprintsOverlap(a, box(2.3, 0, kPi / 4, 1, 1), 0.0));
  EXPECT_FALSE(footprintsOverlap(a, box(2.3, 0, 0, 1, 1), 0.0));
  // Its corner at 2.5 − √2 ≈ 1.086: separated along x.
  EXPECT_FALSE(footprintsOverlap(a, box(2.5, 0, kPi / 4, 1, 1), 0.0));
  // Off A's corner along the diagonal: the bounding boxes overlap, but the diamond's own
  // axis separates them (A reaches √2 ≈ 1.414 along (1, 1)/√2, the diamond starts at
  // 1.9 · √2 − 1 ≈ 1.687).
  const OrientedBox diagonal = box(1.9, 1.9, kPi / 4, 1, 1);
  EXPECT_FALSE(footprintsOverlap(a, diagonal, 0.0));
  EXPECT_FALSE(footprintsOverlap(diagonal, a, 0.0));
  EXPECT_TRUE(footprintsOverlap(a, diagonal, 0.14));  // gap 0.273, grown by 2 · 0.14
}

// ---------------------------------------------------------------- segmentsIntersect

TEST(Segments, Crossing) {
  EXPECT_TRUE(segmentsIntersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_TRUE(segmentsIntersect({0, 0}, {4, 1}, {1, -3}, {2, 5}));
}

TEST(Segments, Parallel) {
  EXPECT_FALSE(segmentsIntersect({0, 0}, {2, 0}, {0, 1}, {2, 1}));
  EXPECT_FALSE(segmentsIntersect({0, 0}, {1, 1}, {1, 0}, {2, 1}));
}

TEST(Segments, CollinearOverlapping) {
  EXPECT_TRUE(segmentsIntersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));
  EXPECT_TRUE(segmentsIntersect({0, 0}, {3, 3}, {1, 1}, {2, 2}));  // one inside the other
}

TEST(Segments, CollinearDisjoint) {
  EXPECT_FALSE(segmentsIntersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));
}

TEST(Segments, TouchingCounts) {
  EXPECT_TRUE(segmentsIntersect({0, 0}, {1, 0}, {1, 0}, {1, 1}));  // shared endpoint
  EXPECT_TRUE(segmentsIntersect({0, 0}, {2, 0}, {1, 0}, {1, 1}));  // T: endpoint on the other
  EXPECT_TRUE(segmentsIntersect({0, 0}, {1, 0}, {1, 0}, {2, 0}));  // collinear, end to end
}

TEST(Segments, Disjoint) {
  EXPECT_FALSE(segmentsIntersect({0, 0}, {1, 0}, {2, 1}, {3, 2}));
  // The lines cross, but outside the second segment.
  EXPECT_FALSE(segmentsIntersect({0, 0}, {2, 2}, {3, 0}, {2.1, 0.9}));
}

TEST(Segments, IsSymmetric) {
  const Eigen::Vector2d pts[][4] = {{{0, 0}, {2, 2}, {0, 2}, {2, 0}},
                                    {{0, 0}, {2, 0}, {0, 1}, {2, 1}},
                                    {{0, 0}, {2, 0}, {1, 0}, {1, 1}},
                                    {{0, 0}, {1, 0}, {2, 1}, {3, 2}}};
  for (const auto& s : pts) {
    const bool r = segmentsIntersect(s[0], s[1], s[2], s[3]);
    EXPECT_EQ(segmentsIntersect(s[2], s[3], s[0], s[1]), r);
    EXPECT_EQ(segmentsIntersect(s[1], s[0], s[3], s[2]), r);
  }
}

// ---------------------------------------------------------------- classes

TEST(ObjectClass, ToStringParseRoundTrip) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kObjectClassCount; ++i) {
    const auto c = static_cast<ObjectClass>(i);
    const std::string_view name = toString(c);
    names.emplace(name);
    const auto parsed = parseObjectClass(name);
    ASSERT_TRUE(parsed.has_value()) << name;
    EXPECT_EQ(*parsed, c);
  }
  EXPECT_EQ(names.size(), kObjectClassCount);
  EXPECT_EQ(toString(ObjectClass::kCable), "cable");
  EXPECT_EQ(toString(ObjectClass::kPetWaste), "pet_waste");
  EXPECT_EQ(toString(ObjectClass::kRobotDock), "robot_dock");
  EXPECT_EQ(toString(ObjectClass::kPowerStrip), "power_strip");
}

TEST(ObjectClass, UnknownNamesDoNotParse) {
  EXPECT_FALSE(parseObjectClass("chair"));
  EXPECT_FALSE(parseObjectClass(""));
  EXPECT_FALSE(parseObjectClass("Sock"));
  EXPECT_FALSE(parseObjectClass("sock "));
  EXPECT_FALSE(parseObjectClass("pet waste"));
}

TEST(ObjectClass, SpecsAreConsistent) {
  const auto& specs = classSpecs();
  double total = 0.0;
  for (std::size_t i = 0; i < kObjectClassCount; ++i) {
    const ClassSpec& s = specs[i];
    SCOPED_TRACE(std::string(toString(s.object_class)));
    EXPECT_EQ(s.object_class, static_cast<ObjectClass>(i));
    EXPECT_EQ(&classSpec(s.object_class), &s);
    EXPECT_GT(s.frequency, 0.0);
    total += s.frequency;
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(s.size_min[k], 0.0);
      EXPECT_LE(s.size_min[k], s.size_max[k]);
    }
    EXPECT_GE(s.size_min.x(), s.size_min.y());  // length ≥ width
    EXPECT_GE(s.size_max.x(), s.size_max.y());
    EXPECT_FALSE(s.confused_with.empty());
    for (const ObjectClass other : s.confused_with) EXPECT_NE(other, s.object_class);
  }
  EXPECT_GT(total, 0.0);
}

TEST(ObjectClass, FurnitureTypeNames) {
  EXPECT_EQ(toString(FurnitureType::kSofa), "sofa");
  EXPECT_EQ(toString(FurnitureType::kBed), "bed");
  EXPECT_EQ(toString(FurnitureType::kCabinet), "cabinet");
  EXPECT_EQ(toString(FurnitureType::kTable), "table");
  EXPECT_EQ(toString(FurnitureType::kChair), "chair");
  const auto onLegs = [](FurnitureType t) {
    Furniture f;
    f.type = t;
    return f.onLegs();
  };
  EXPECT_TRUE(onLegs(FurnitureType::kTable));
  EXPECT_TRUE(onLegs(FurnitureType::kChair));
  EXPECT_FALSE(onLegs(FurnitureType::kSofa));
  EXPECT_FALSE(onLegs(FurnitureType::kBed));
  EXPECT_FALSE(onLegs(FurnitureType::kCabinet));
}

// ---------------------------------------------------------------- Wall and Scene

TEST(Scene, WallBoxCoversWallWithThickness) {
  const Wall w{{0, 0}, {4, 0}, 0.1};
  const OrientedBox b = w.box(2.5);
  EXPECT_NEAR((b.center_xy - Eigen::Vector2d(2, 0)).norm(), 0.0, kEps);
  EXPECT_NEAR(b.yaw, 0.0, kEps);
  // Half the thickness beyond each end, so that walls meeting at a corner close it.
  EXPECT_NEAR(b.half_extent.x(), 2.05, kEps);
  EXPECT_NEAR(b.half_extent.y(), 0.05, kEps);
  EXPECT_EQ(b.z_min, 0.0);
  EXPECT_EQ(b.z_max, 2.5);

  const OrientedBox v = Wall{{1, 1}, {1, 3}, 0.2}.box(2.0);
  EXPECT_NEAR((v.center_xy - Eigen::Vector2d(1, 2)).norm(), 0.0, kEps);
  EXPECT_NEAR(v.yaw, kPi / 2, kEps);
  EXPECT_NEAR(v.distanceXY({1.1, 2.0}), 0.0, kEps);
  EXPECT_NEAR(v.distanceXY({1.0, 3.1}), 0.0, 1e-12);
  EXPECT_NEAR(v.distanceXY({1.5, 2.0}), 0.4, kEps);
  EXPECT_NEAR(v.distanceXY({1.0, 3.5}), 0.4, kEps);
}

// Two rooms side by side, [0, 4] × [0, 3] and [4, 7] × [0, 3], with a doorway at (4, 1.5)
// in the wall between them.
Scene twoRooms() {
  Scene s;
  s.bounds = Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(7, 3));
  s.rooms.push_back({0, Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 3))});
  s.rooms.push_back({1, Eigen::AlignedBox2d(Eigen::Vector2d(4, 0), Eigen::Vector2d(7, 3))});
  s.walls = {{{0, 0}, {7, 0}, 0.1}, {{7, 0}, {7, 3}, 0.1}, {{7, 3}, {0, 3}, 0.1},
             {{0, 3}, {0, 0}, 0.1}, {{4, 0}, {4, 1}, 0.1}, {{4, 2}, {4, 3}, 0.1}};
  s.doorways.push_back({{4, 1.5}, {0, 1}, 1.0});
  return s;
}

TEST(Scene, RoomAt) {
  const Scene s = twoRooms();
  EXPECT_EQ(s.roomAt({1, 1}), 0);
  EXPECT_EQ(s.roomAt({3.99, 2.9}), 0);
  EXPECT_EQ(s.roomAt({5, 1}), 1);
  EXPECT_EQ(s.roomAt({6.9, 0.1}), 1);
  EXPECT_EQ(s.roomAt({8, 1}), -1);
  EXPECT_EQ(s.roomAt({2, -0.1}), -1);
  EXPECT_EQ(s.roomAt({2, 3.5}), -1);
}

TEST(Scene, WallBetween) {
  const Scene s = twoRooms();
  EXPECT_FALSE(s.wallBetween({1, 1}, {3, 2}));          // within a room
  EXPECT_TRUE(s.wallBetween({3, 0.5}, {5, 0.5}));       // through the lower wall piece
  EXPECT_TRUE(s.wallBetween({3, 2.5}, {5, 2.5}));       // through the upper one
  EXPECT_FALSE(s.wallBetween({3, 1.5}, {5, 1.5}));      // through the doorway
  EXPECT_FALSE(s.wallBetween({3.5, 1.2}, {4.5, 1.8}));  // slanted through the doorway
  EXPECT_TRUE(s.wallBetween({1, 1}, {1, 4}));           // out through the outer wall
  EXPECT_TRUE(s.wallBetween({3, 1}, {5, 1}));           // grazes the end of a wall piece
  EXPECT_EQ(s.wallBetween({5, 0.5}, {3, 0.5}), s.wallBetween({3, 0.5}, {5, 0.5}));
}

TEST(Scene, FreeFloorAreaSubtractsSolidFurnitureOnly) {
  Scene s = twoRooms();
  EXPECT_DOUBLE_EQ(s.freeFloorArea(), 12.0 + 9.0);
  s.furniture.push_back({FurnitureType::kSofa, 0, box(2, 0.5, 0, 1.0, 0.4), {}});
  EXPECT_NEAR(s.freeFloorArea(), 21.0 - 1.6, 1e-12);
  // A table and a chair stand on legs: the floor under them stays free.
  s.furniture.push_back({FurnitureType::kTable, 1, box(5.5, 1.5, 0, 0.6, 0.4), {}});
  s.furniture.push_back({FurnitureType::kChair, 1, box(5.5, 2.4, 0, 0.2, 0.2), {}});
  EXPECT_NEAR(s.freeFloorArea(), 21.0 - 1.6, 1e-12);
  // A turned cabinet: its area does not depend on its yaw.
  s.furniture.push_back({FurnitureType::kCabinet, 1, box(6, 2, 0.7, 0.5, 0.25), {}});
  EXPECT_NEAR(s.freeFloorArea(), 21.0 - 1.6 - 0.5, 1e-12);
}

TEST(Scene, FreeFloorAreaIsNeverNegative) {
  Scene s = twoRooms();
  s.furniture.push_back({FurnitureType::kBed, 0, box(2, 1.5, 0, 10, 10), {}});
  EXPECT_EQ(s.freeFloorArea(), 0.0);
}

}  // namespace
}  // namespace voxmatch::sim
