#include "voxmatch/sim/home.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "voxmatch/core/error.hpp"
#include "voxmatch/sim/coverage.hpp"

namespace voxmatch::sim {
namespace {

constexpr int kSeeds = 20;

Scene home(const HomeOptions& options, std::uint64_t seed) {
  Rng rng = Rng::forStream(seed, 0);
  return generateHome(options, rng);
}

HomeOptions withClutter(ClutterLevel level) {
  HomeOptions o;
  o.clutter = level;
  return o;
}

// Floor-plane distance between two footprints (0 when they overlap): for convex polygons
// the closest pair always involves a corner of one of them.
double footprintDistance(const OrientedBox& a, const OrientedBox& b) {
  if (footprintsOverlap(a, b, 0.0)) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (const auto& c : a.footprint()) d = std::min(d, b.distanceXY(c));
  for (const auto& c : b.footprint()) d = std::min(d, a.distanceXY(c));
  return d;
}

double objectDistance(const SceneObject& a, const SceneObject& b) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& pa : a.parts) {
    for (const auto& pb : b.parts) d = std::min(d, footprintDistance(pa, pb));
  }
  return d;
}

// Per object, the distance to its nearest other object.
std::vector<double> nearestNeighbourDistances(const Scene& s) {
  std::vector<double> out;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < s.objects.size(); ++j) {
      if (i != j) d = std::min(d, objectDistance(s.objects[i], s.objects[j]));
    }
    if (std::isfinite(d)) out.push_back(d);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

bool insideRoom(const Room& room, const OrientedBox& b) {
  for (const auto& c : b.footprint()) {
    if (!room.bounds.contains(c)) return false;
  }
  return true;
}

// ---------------------------------------------------------------- names and defaults

TEST(Home, ClutterLevelRoundTrip) {
  for (const auto level : {ClutterLevel::kSparse, ClutterLevel::kNormal, ClutterLevel::kCluttered,
                           ClutterLevel::kMixed}) {
    const auto parsed = parseClutterLevel(toString(level));
    ASSERT_TRUE(parsed.has_value()) << toString(level);
    EXPECT_EQ(*parsed, level);
  }
  EXPECT_EQ(toString(ClutterLevel::kSparse), "sparse");
  EXPECT_EQ(toString(ClutterLevel::kNormal), "normal");
  EXPECT_EQ(toString(ClutterLevel::kCluttered), "cluttered");
  EXPECT_EQ(toString(ClutterLevel::kMixed), "mixed");
  EXPECT_FALSE(parseClutterLevel("messy"));
  EXPECT_FALSE(parseClutterLevel(""));
  EXPECT_FALSE(parseClutterLevel("Sparse"));
}

TEST(Home, DefaultDensityOrdered) {
  EXPECT_DOUBLE_EQ(defaultDensity(ClutterLevel::kSparse), 0.25);
  EXPECT_DOUBLE_EQ(defaultDensity(ClutterLevel::kNormal), 0.6);
  EXPECT_DOUBLE_EQ(defaultDensity(ClutterLevel::kCluttered), 1.2);
  EXPECT_LT(defaultDensity(ClutterLevel::kSparse), defaultDensity(ClutterLevel::kNormal));
  EXPECT_LT(defaultDensity(ClutterLevel::kNormal), defaultDensity(ClutterLevel::kCluttered));
}

// ---------------------------------------------------------------- options

TEST(HomeOptions, DefaultsAreValid) {
  EXPECT_NO_THROW(HomeOptions{}.validate());
  HomeOptions o;
  o.density_per_m2 = -1.0;  // ≤ 0: the level's default
  EXPECT_NO_THROW(o.validate());
  o.density_per_m2 = 5.0;
  EXPECT_NO_THROW(o.validate());
  o = HomeOptions{};
  o.min_rooms = o.max_rooms = 6;
  EXPECT_NO_THROW(o.validate());
  o.min_rooms = o.max_rooms = 1;
  EXPECT_NO_THROW(o.validate());
}

void expectRejected(const HomeOptions& o, const std::string& field) {
  try {
    o.validate();
    ADD_FAILURE() << "validate() accepted a bad " << field;
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), field) << e.what();
  }
}

TEST(HomeOptions, RejectsBadRoomCounts) {
  HomeOptions o;
  o.min_rooms = 0;
  expectRejected(o, "rooms");
  o = HomeOptions{};
  o.max_rooms = 7;
  expectRejected(o, "rooms");
  o = HomeOptions{};
  o.min_rooms = 3;
  o.max_rooms = 2;
  expectRejected(o, "rooms");
}

TEST(HomeOptions, RejectsBadSizes) {
  HomeOptions o;
  o.min_room_side_m = 1.0;
  expectRejected(o, "min_room_side_m");
  o = HomeOptions{};
  o.min_room_side_m = 11.0;
  expectRejected(o, "min_room_side_m");
  o = HomeOptions{};
  o.room_area_max_m2 = 8.0;  // below room_area_min_m2
  expectRejected(o, "room_area_m2");
  o = HomeOptions{};
  o.room_area_min_m2 = 4.0;  // below min_room_side_m² = 5.76
  expectRejected(o, "room_area_m2");
  o = HomeOptions{};
  o.room_area_max_m2 = 250.0;
  expectRejected(o, "room_area_m2");
}

TEST(HomeOptions, RejectsBadDensity) {
  HomeOptions o;
  o.density_per_m2 = 6.0;
  expectRejected(o, "density_per_m2");
  o.density_per_m2 = std::numeric_limits<double>::quiet_NaN();
  expectRejected(o, "density_per_m2");
  o.density_per_m2 = std::numeric_limits<double>::infinity();
  expectRejected(o, "density_per_m2");
}

TEST(HomeOptions, RejectsBadWallsAndDoorways) {
  HomeOptions o;
  o.doorway_width_m = 0.3;
  expectRejected(o, "doorway_width_m");
  o.doorway_width_m = 2.0;  // wider than min_room_side_m − 0.6 = 1.8
  expectRejected(o, "doorway_width_m");
  o = HomeOptions{};
  o.wall_height_m = 0.3;
  expectRejected(o, "wall");
  o = HomeOptions{};
  o.wall_thickness_m = 0.0;
  expectRejected(o, "wall");
  o.wall_thickness_m = 0.6;
  expectRejected(o, "wall");
  o = HomeOptions{};
  o.false_positive_sites_max = -1;
  expectRejected(o, "false_positive_sites_max");
  o.false_positive_sites_max = 21;
  expectRejected(o, "false_positive_sites_max");
}

TEST(Home, GenerateRejectsBadOptions) {
  HomeOptions o;
  o.max_rooms = 7;
  Rng rng(1);
  EXPECT_THROW((void)generateHome(o, rng), OptionError);
}

// ---------------------------------------------------------------- floor plan

TEST(Home, RoomCountAtMostMaxRooms) {
  HomeOptions o;
  o.min_rooms = 2;
  o.max_rooms = 4;
  std::map<std::size_t, int> seen;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    EXPECT_GE(s.rooms.size(), 1u) << "seed " << seed;
    EXPECT_LE(s.rooms.size(), 4u) << "seed " << seed;
    ++seen[s.rooms.size()];
  }
  EXPECT_GE(seen.size(), 2u);  // the count is drawn, not fixed
  o.min_rooms = o.max_rooms = 1;
  for (int seed = 0; seed < 5; ++seed) {
    EXPECT_EQ(home(o, static_cast<std::uint64_t>(seed)).rooms.size(), 1u);
  }
}

// Bug: splitFloorPlan sizes the home for the drawn room count but gives up when no room can
// be split into two rooms of min_room_side_m (2.4 m), so homes can have fewer rooms than
// min_rooms: with default options and min_rooms = max_rooms = 2, stream (33, 0) gives one
// room; with 3 rooms, stream (2, 0) gives two. Enable once the room count is honoured.
TEST(Home, RoomCountAtLeastMinRooms) {
  HomeOptions o;
  o.min_rooms = o.max_rooms = 2;
  EXPECT_EQ(home(o, 33).rooms.size(), 2u);
  o.min_rooms = o.max_rooms = 3;
  EXPECT_EQ(home(o, 2).rooms.size(), 3u);
  for (const int n : {2, 3, 4, 5, 6}) {
    o.min_rooms = o.max_rooms = n;
    for (int seed = 0; seed < 50; ++seed) {
      EXPECT_EQ(home(o, static_cast<std::uint64_t>(seed)).rooms.size(), static_cast<std::size_t>(n))
          << n << " rooms, seed " << seed;
    }
  }
}

TEST(Home, SingleRoomHomeHasNoDoorways) {
  HomeOptions o;
  o.min_rooms = o.max_rooms = 1;
  for (int seed = 0; seed < 5; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    ASSERT_EQ(s.rooms.size(), 1u);
    EXPECT_TRUE(s.doorways.empty());
    EXPECT_EQ(s.walls.size(), 4u);
    EXPECT_GE(s.rooms[0].bounds.sizes().minCoeff(), o.min_room_side_m);
  }
}

TEST(Home, RoomsTileTheBounds) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(HomeOptions{}, static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    double area = 0.0;
    for (std::size_t i = 0; i < s.rooms.size(); ++i) {
      const Room& r = s.rooms[i];
      EXPECT_EQ(r.id, static_cast<int>(i));
      EXPECT_GE(r.bounds.sizes().minCoeff(), HomeOptions{}.min_room_side_m - 1e-9);
      EXPECT_TRUE(s.bounds.contains(r.bounds));
      area += r.area();
      for (std::size_t j = i + 1; j < s.rooms.size(); ++j) {
        // Rooms may share an edge but not overlap.
        EXPECT_NEAR(r.bounds.intersection(s.rooms[j].bounds).volume(), 0.0, 1e-9);
      }
    }
    EXPECT_NEAR(area, s.bounds.volume(), 1e-9);
    EXPECT_EQ(s.bounds.min(), Eigen::Vector2d(0, 0));
  }
}

TEST(Home, DoorwaysAreGapsInInteriorWalls) {
  HomeOptions o;
  o.min_rooms = 3;
  o.max_rooms = 5;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    // Each split adds one wall with one doorway.
    EXPECT_EQ(s.doorways.size(), s.rooms.size() - 1);
    for (const Doorway& d : s.doorways) {
      EXPECT_NEAR(d.along.norm(), 1.0, 1e-12);
      EXPECT_DOUBLE_EQ(d.width_m, o.doorway_width_m);
      const Eigen::Vector2d normal(-d.along.y(), d.along.x());
      // Strictly inside the home: not on an outer wall.
      EXPECT_GT(d.center.x(), s.bounds.min().x() + 0.5);
      EXPECT_LT(d.center.x(), s.bounds.max().x() - 0.5);
      EXPECT_GT(d.center.y(), s.bounds.min().y() + 0.5);
      EXPECT_LT(d.center.y(), s.bounds.max().y() - 0.5);
      // Nothing blocks the way through it, and it joins two different rooms.
      const Eigen::Vector2d front = d.center + 0.3 * normal;
      const Eigen::Vector2d back = d.center - 0.3 * normal;
      EXPECT_FALSE(s.wallBetween(front, back));
      const int room_front = s.roomAt(front);
      const int room_back = s.roomAt(back);
      EXPECT_GE(room_front, 0);
      EXPECT_GE(room_back, 0);
      EXPECT_NE(room_front, room_back);
      // The whole width is open (just inside its edges) ...
      const double inner = 0.5 * d.width_m - 0.02;
      EXPECT_FALSE(s.wallBetween(front + inner * d.along, back + inner * d.along));
      EXPECT_FALSE(s.wallBetween(front - inner * d.along, back - inner * d.along));
      // ... and the wall it is cut from continues on both sides.
      const double outer = 0.5 * d.width_m + 0.02;
      EXPECT_TRUE(s.wallBetween(front + outer * d.along, back + outer * d.along));
      EXPECT_TRUE(s.wallBetween(front - outer * d.along, back - outer * d.along));
    }
  }
}

TEST(Home, WallsAreAxisAlignedPiecesInsideTheBounds) {
  HomeOptions o;
  o.min_rooms = 3;
  o.max_rooms = 6;
  for (int seed = 0; seed < 10; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_GE(s.walls.size(), 4u);
    for (const Wall& w : s.walls) {
      EXPECT_GT((w.b - w.a).norm(), 0.0);
      EXPECT_TRUE(w.a.x() == w.b.x() || w.a.y() == w.b.y());
      EXPECT_TRUE(s.bounds.contains(w.a));
      EXPECT_TRUE(s.bounds.contains(w.b));
      EXPECT_DOUBLE_EQ(w.thickness_m, o.wall_thickness_m);
    }
    EXPECT_DOUBLE_EQ(s.wall_height_m, o.wall_height_m);
  }
}

// ---------------------------------------------------------------- furniture

TEST(Home, FurnitureStaysInItsRoomAndClearOfDoorways) {
  HomeOptions o;
  o.min_rooms = 2;
  o.max_rooms = 5;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_FALSE(s.furniture.empty());
    for (const Furniture& f : s.furniture) {
      ASSERT_GE(f.room, 0);
      ASSERT_LT(f.room, static_cast<int>(s.rooms.size()));
      EXPECT_TRUE(insideRoom(s.rooms[static_cast<std::size_t>(f.room)], f.extent))
          << toString(f.type);
      EXPECT_FALSE(f.parts.empty());
      for (const Doorway& d : s.doorways) {
        EXPECT_GE(f.extent.distanceXY(d.center), 0.5 * d.width_m) << toString(f.type);
      }
      if (!f.onLegs()) {
        ASSERT_EQ(f.parts.size(), 1u);
        EXPECT_EQ(f.parts[0].center_xy, f.extent.center_xy);
      } else {
        // Four legs reaching the floor, inside the extent, plus the top (and seat back).
        int legs = 0;
        for (const OrientedBox& p : f.parts) {
          if (p.z_min == 0.0) ++legs;
          EXPECT_LE(f.extent.distanceXY(p.center_xy), 1e-9);
        }
        EXPECT_EQ(legs, 4) << toString(f.type);
      }
    }
  }
}

// ---------------------------------------------------------------- objects

TEST(Home, ObjectIdsAndShapes) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(withClutter(ClutterLevel::kNormal), static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_FALSE(s.objects.empty());
    int docks = 0;
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      const SceneObject& obj = s.objects[i];
      EXPECT_EQ(obj.id.value(), static_cast<std::int64_t>(i));
      if (obj.object_class == ObjectClass::kCable) {
        EXPECT_GE(obj.parts.size(), 3u);
        EXPECT_LE(obj.parts.size(), 5u);
      } else {
        ASSERT_EQ(obj.parts.size(), 1u) << toString(obj.object_class);
        EXPECT_EQ(obj.parts[0].center_xy, obj.extent.center_xy);
      }
      if (obj.object_class == ObjectClass::kRobotDock) ++docks;
      // Sizes within the class's ranges (a cable's extent is its chord, not its length).
      const ClassSpec& spec = classSpec(obj.object_class);
      const double height = obj.extent.z_max - obj.extent.z_min;
      EXPECT_EQ(obj.extent.z_min, 0.0);
      EXPECT_GE(height, spec.size_min.z() - 1e-12);
      EXPECT_LE(height, spec.size_max.z() + 1e-12);
      if (obj.object_class != ObjectClass::kCable) {
        EXPECT_GE(2 * obj.extent.half_extent.x(), spec.size_min.x() - 1e-12);
        EXPECT_LE(2 * obj.extent.half_extent.x(), spec.size_max.x() + 1e-12);
      }
    }
    EXPECT_LE(docks, 1);
  }
}

TEST(Home, ObjectsLieInsideTheirRoom) {
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(withClutter(ClutterLevel::kCluttered), static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    for (const SceneObject& obj : s.objects) {
      ASSERT_GE(obj.room, 0);
      ASSERT_LT(obj.room, static_cast<int>(s.rooms.size()));
      const Room& room = s.rooms[static_cast<std::size_t>(obj.room)];
      for (const OrientedBox& p : obj.parts) {
        EXPECT_TRUE(insideRoom(room, p)) << "object " << obj.id;
        EXPECT_EQ(s.roomAt(p.center_xy), obj.room) << "object " << obj.id;
      }
    }
  }
}

TEST(Home, ObjectsDoNotOverlapEachOtherFurnitureOrWalls) {
  for (const auto level : {ClutterLevel::kNormal, ClutterLevel::kCluttered}) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      const Scene s = home(withClutter(level), static_cast<std::uint64_t>(seed));
      SCOPED_TRACE(std::string(toString(level)) + " seed " + std::to_string(seed));
      for (std::size_t i = 0; i < s.objects.size(); ++i) {
        const SceneObject& obj = s.objects[i];
        for (const OrientedBox& p : obj.parts) {
          for (std::size_t j = i + 1; j < s.objects.size(); ++j) {
            for (const OrientedBox& q : s.objects[j].parts) {
              EXPECT_FALSE(footprintsOverlap(p, q, 0.0)) << obj.id << " vs " << s.objects[j].id;
            }
          }
          for (const Furniture& f : s.furniture) {
            if (!f.onLegs()) {
              EXPECT_FALSE(footprintsOverlap(p, f.extent, 0.0))
                  << obj.id << " vs " << toString(f.type);
              continue;
            }
            for (const OrientedBox& part : f.parts) {
              if (part.z_min == 0.0) {
                EXPECT_FALSE(footprintsOverlap(p, part, 0.0))
                    << obj.id << " vs leg of " << toString(f.type);
              }
            }
          }
          for (const Wall& w : s.walls) {
            EXPECT_FALSE(footprintsOverlap(p, w.box(s.wall_height_m), 0.0)) << obj.id;
          }
          for (const Doorway& d : s.doorways) {
            EXPECT_GE(p.distanceXY(d.center), 0.5 * d.width_m) << obj.id;
          }
          for (const FalsePositiveSite& site : s.false_positive_sites) {
            EXPECT_FALSE(footprintsOverlap(p, site.extent, 0.0)) << obj.id;
          }
        }
      }
    }
  }
}

TEST(Home, FalsePositiveSitesAreFlatAndBounded) {
  HomeOptions o;
  o.false_positive_sites_max = 3;
  int total = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_LE(s.false_positive_sites.size(), 3u);
    total += static_cast<int>(s.false_positive_sites.size());
    for (std::size_t i = 0; i < s.false_positive_sites.size(); ++i) {
      const FalsePositiveSite& site = s.false_positive_sites[i];
      EXPECT_EQ(site.id, static_cast<int>(i));
      EXPECT_EQ(site.extent.z_min, 0.0);
      EXPECT_LT(site.extent.z_max, 0.01);
      EXPECT_GE(s.roomAt(site.extent.center_xy), 0);
    }
  }
  EXPECT_GT(total, 0);
  o.false_positive_sites_max = 0;
  for (int seed = 0; seed < 5; ++seed) {
    EXPECT_TRUE(home(o, static_cast<std::uint64_t>(seed)).false_positive_sites.empty());
  }
}

TEST(Home, GroupsHaveAtLeastTwoMembers) {
  int groups = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(withClutter(ClutterLevel::kCluttered), static_cast<std::uint64_t>(seed));
    std::map<int, int> members;
    for (const SceneObject& obj : s.objects) {
      EXPECT_GE(obj.group, -1);
      if (obj.group >= 0) ++members[obj.group];
    }
    for (const auto& [group, n] : members) EXPECT_GE(n, 2) << "seed " << seed << " group " << group;
    groups += static_cast<int>(members.size());
  }
  EXPECT_GE(groups, kSeeds);  // cluttered homes have groups: several per home on average
}

TEST(Home, SparseHomesHaveNoGroups) {
  for (int seed = 0; seed < 10; ++seed) {
    const Scene s = home(withClutter(ClutterLevel::kSparse), static_cast<std::uint64_t>(seed));
    for (const SceneObject& obj : s.objects) EXPECT_EQ(obj.group, -1);
  }
}

TEST(Home, ClutteredHomesPutObjectsCloserTogetherThanSparseOnes) {
  std::vector<double> sparse;
  std::vector<double> cluttered;
  double sparse_per_m2 = 0.0;
  double cluttered_per_m2 = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene a = home(withClutter(ClutterLevel::kSparse), static_cast<std::uint64_t>(seed));
    const Scene b = home(withClutter(ClutterLevel::kCluttered), static_cast<std::uint64_t>(seed));
    for (const double d : nearestNeighbourDistances(a)) sparse.push_back(d);
    for (const double d : nearestNeighbourDistances(b)) cluttered.push_back(d);
    sparse_per_m2 += static_cast<double>(a.objects.size()) / a.freeFloorArea() / kSeeds;
    cluttered_per_m2 += static_cast<double>(b.objects.size()) / b.freeFloorArea() / kSeeds;
    // Sparse placement keeps its 0.35 m gap between any two objects.
    for (const double d : nearestNeighbourDistances(a)) EXPECT_GE(d, 0.35 - 1e-9);
  }
  ASSERT_FALSE(sparse.empty());
  ASSERT_FALSE(cluttered.empty());
  EXPECT_LT(median(cluttered), 0.5 * median(sparse));
  const auto close =
      std::count_if(cluttered.begin(), cluttered.end(), [](double d) { return d < 0.3; });
  EXPECT_GT(static_cast<double>(close) / static_cast<double>(cluttered.size()), 0.5);
  EXPECT_GT(cluttered_per_m2, 2.0 * sparse_per_m2);
}

TEST(Home, DensityOptionScalesObjectCount) {
  HomeOptions low;
  low.density_per_m2 = 0.2;
  HomeOptions high = low;
  high.density_per_m2 = 1.0;
  std::size_t n_low = 0;
  std::size_t n_high = 0;
  for (int seed = 0; seed < 10; ++seed) {
    n_low += home(low, static_cast<std::uint64_t>(seed)).objects.size();
    n_high += home(high, static_cast<std::uint64_t>(seed)).objects.size();
  }
  EXPECT_GT(n_high, 3 * n_low);
}

TEST(Home, MixedLevelGeneratesHomes) {
  const HomeOptions o = withClutter(ClutterLevel::kMixed);
  for (int seed = 0; seed < 10; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    EXPECT_FALSE(s.rooms.empty());
    EXPECT_FALSE(s.objects.empty());
  }
}

// ---------------------------------------------------------------- determinism and reach

void expectSameBox(const OrientedBox& a, const OrientedBox& b) {
  EXPECT_EQ(a.center_xy, b.center_xy);
  EXPECT_EQ(a.yaw, b.yaw);
  EXPECT_EQ(a.half_extent, b.half_extent);
  EXPECT_EQ(a.z_min, b.z_min);
  EXPECT_EQ(a.z_max, b.z_max);
}

TEST(Home, SameSeedGivesSameHome) {
  const HomeOptions o = withClutter(ClutterLevel::kCluttered);
  for (const std::uint64_t seed : {3u, 11u}) {
    const Scene a = home(o, seed);
    const Scene b = home(o, seed);
    EXPECT_EQ(a.bounds.min(), b.bounds.min());
    EXPECT_EQ(a.bounds.max(), b.bounds.max());
    ASSERT_EQ(a.rooms.size(), b.rooms.size());
    for (std::size_t i = 0; i < a.rooms.size(); ++i) {
      EXPECT_EQ(a.rooms[i].bounds.min(), b.rooms[i].bounds.min());
      EXPECT_EQ(a.rooms[i].bounds.max(), b.rooms[i].bounds.max());
    }
    ASSERT_EQ(a.walls.size(), b.walls.size());
    for (std::size_t i = 0; i < a.walls.size(); ++i) {
      EXPECT_EQ(a.walls[i].a, b.walls[i].a);
      EXPECT_EQ(a.walls[i].b, b.walls[i].b);
    }
    ASSERT_EQ(a.doorways.size(), b.doorways.size());
    for (std::size_t i = 0; i < a.doorways.size(); ++i) {
      EXPECT_EQ(a.doorways[i].center, b.doorways[i].center);
    }
    ASSERT_EQ(a.furniture.size(), b.furniture.size());
    for (std::size_t i = 0; i < a.furniture.size(); ++i) {
      EXPECT_EQ(a.furniture[i].type, b.furniture[i].type);
      expectSameBox(a.furniture[i].extent, b.furniture[i].extent);
      ASSERT_EQ(a.furniture[i].parts.size(), b.furniture[i].parts.size());
    }
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
      EXPECT_EQ(a.objects[i].object_class, b.objects[i].object_class);
      EXPECT_EQ(a.objects[i].group, b.objects[i].group);
      expectSameBox(a.objects[i].extent, b.objects[i].extent);
      ASSERT_EQ(a.objects[i].parts.size(), b.objects[i].parts.size());
      for (std::size_t k = 0; k < a.objects[i].parts.size(); ++k) {
        expectSameBox(a.objects[i].parts[k], b.objects[i].parts[k]);
      }
    }
    ASSERT_EQ(a.false_positive_sites.size(), b.false_positive_sites.size());
    for (std::size_t i = 0; i < a.false_positive_sites.size(); ++i) {
      expectSameBox(a.false_positive_sites[i].extent, b.false_positive_sites[i].extent);
    }
  }
}

TEST(Home, DifferentSeedsGiveDifferentHomes) {
  const Scene a = home(HomeOptions{}, 1);
  const Scene b = home(HomeOptions{}, 2);
  EXPECT_NE(a.bounds.max(), b.bounds.max());
}

TEST(Home, EveryRoomHasReachableFloor) {
  HomeOptions o = withClutter(ClutterLevel::kCluttered);
  o.min_rooms = 2;
  o.max_rooms = 5;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const Scene s = home(o, static_cast<std::uint64_t>(seed));
    SCOPED_TRACE("seed " + std::to_string(seed));
    const OccupancyGrid grid(s, 0.05, 0.19);
    for (const Room& room : s.rooms) {
      int reachable = 0;
      int samples = 0;
      const Eigen::Vector2d lo = room.bounds.min();
      const Eigen::Vector2d size = room.bounds.sizes();
      for (double fx = 0.05; fx < 1.0; fx += 0.1) {
        for (double fy = 0.05; fy < 1.0; fy += 0.1) {
          ++samples;
          if (grid.reachable(lo + Eigen::Vector2d(fx * size.x(), fy * size.y()))) ++reachable;
        }
      }
      // Not just a cell: furniture, clutter and the 0.19 m margin along the walls leave
      // from about a sixth to a half of a room's floor to the robot's centre.
      EXPECT_GE(reachable, samples / 10) << "room " << room.id;
    }
  }
}

}  // namespace
}  // namespace voxmatch::sim
