#include "voxmatch/sim/home.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::sim {
namespace {

constexpr double kPi = std::numbers::pi;

struct Level {
  double group_probability;
  double min_gap_m;  ///< edge-to-edge gap between objects
};

Level levelSettings(ClutterLevel level) {
  switch (level) {
    case ClutterLevel::kSparse:
      return {0.0, 0.35};
    case ClutterLevel::kNormal:
      return {0.25, 0.08};
    case ClutterLevel::kCluttered:
    case ClutterLevel::kMixed:
      return {0.75, 0.03};
  }
  return {0.25, 0.08};
}

OrientedBox makeBox(const Eigen::Vector2d& center, double yaw, double length, double width,
                    double z_min, double z_max) {
  OrientedBox b;
  b.center_xy = center;
  b.yaw = yaw;
  b.half_extent = Eigen::Vector2d(0.5 * length, 0.5 * width);
  b.z_min = z_min;
  b.z_max = z_max;
  return b;
}

Eigen::Vector2d direction(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

// ---------------------------------------------------------------- floor plan

struct FloorPlan {
  std::vector<Eigen::AlignedBox2d> rooms;
  std::vector<Wall> walls;  // whole walls, before doorways are cut
  std::vector<Doorway> doorways;
};

// One try at splitting a home of n_rooms × mean_area into n_rooms rooms; may end with fewer
// when no room can be split into two at least min_room_side_m wide.
FloorPlan trySplit(const HomeOptions& o, int n_rooms, double mean_area, Rng& rng) {
  const double aspect = rng.uniform(1.0, 1.6);
  double width = std::sqrt(n_rooms * mean_area * aspect);
  double height = n_rooms * mean_area / width;
  width = std::max(width, o.min_room_side_m);
  height = std::max(height, o.min_room_side_m);
  FloorPlan plan;
  plan.rooms.emplace_back(Eigen::Vector2d(0, 0), Eigen::Vector2d(width, height));
  const Eigen::Vector2d corners[4] = {{0, 0}, {width, 0}, {width, height}, {0, height}};
  for (int i = 0; i < 4; ++i)
    plan.walls.push_back({corners[i], corners[(i + 1) % 4], o.wall_thickness_m});

  std::vector<bool> splittable(1, true);
  while (static_cast<int>(plan.rooms.size()) < n_rooms) {
    int best = -1;
    for (std::size_t i = 0; i < plan.rooms.size(); ++i) {
      if (splittable[i] && (best < 0 || plan.rooms[i].volume() >
                                            plan.rooms[static_cast<std::size_t>(best)].volume())) {
        best = static_cast<int>(i);
      }
    }
    if (best < 0) break;
    const Eigen::AlignedBox2d room = plan.rooms[static_cast<std::size_t>(best)];
    const Eigen::Vector2d size = room.sizes();
    const int axis = size.x() >= size.y() ? 0 : 1;  // split across the longer side
    const double length = size[axis];
    bool done = false;
    for (int attempt = 0; attempt < 30 && !done; ++attempt) {
      const double c = room.min()[axis] + rng.uniform(0.35, 0.65) * length;
      if (c - room.min()[axis] < o.min_room_side_m || room.max()[axis] - c < o.min_room_side_m) {
        continue;
      }
      Eigen::Vector2d a = room.min();
      Eigen::Vector2d b = room.max();
      a[axis] = c;
      b[axis] = c;
      // Keep clear of doorways on the walls this one would join.
      bool conflict = false;
      for (const Doorway& d : plan.doorways) {
        if ((d.center - a).norm() < 0.5 * d.width_m + 0.4 ||
            (d.center - b).norm() < 0.5 * d.width_m + 0.4) {
          conflict = true;
        }
      }
      if (conflict) continue;
      const double wall_length = (b - a).norm();
      const double margin = 0.5 * o.doorway_width_m + 0.3;
      if (wall_length < 2 * margin) continue;
      const Eigen::Vector2d along = (b - a) / wall_length;
      plan.walls.push_back({a, b, o.wall_thickness_m});
      plan.doorways.push_back(
          {a + along * rng.uniform(margin, wall_length - margin), along, o.doorway_width_m});
      Eigen::AlignedBox2d low = room;
      Eigen::AlignedBox2d high = room;
      low.max()[axis] = c;
      high.min()[axis] = c;
      plan.rooms[static_cast<std::size_t>(best)] = low;
      plan.rooms.push_back(high);
      splittable.push_back(true);
      done = true;
    }
    if (!done) splittable[static_cast<std::size_t>(best)] = false;
  }
  return plan;
}

// Draws the number of rooms and splits until a plan has exactly that many, growing the home
// a little after every ten failed tries.
FloorPlan splitFloorPlan(const HomeOptions& o, Rng& rng) {
  const int n_rooms = static_cast<int>(rng.integer(o.min_rooms, o.max_rooms));
  double mean_area = rng.uniform(o.room_area_min_m2, o.room_area_max_m2);
  for (int attempt = 1;; ++attempt) {
    FloorPlan plan = trySplit(o, n_rooms, mean_area, rng);
    if (static_cast<int>(plan.rooms.size()) == n_rooms) return plan;
    if (attempt % 10 == 0) mean_area *= 1.1;
  }
}

// Cuts each wall where doorways lie on it.
std::vector<Wall> cutDoorways(const std::vector<Wall>& walls, const std::vector<Doorway>& doors) {
  std::vector<Wall> pieces;
  for (const Wall& w : walls) {
    const Eigen::Vector2d d = w.b - w.a;
    const double length = d.norm();
    const Eigen::Vector2d along = d / length;
    std::vector<std::pair<double, double>> gaps;
    for (const Doorway& door : doors) {
      const Eigen::Vector2d rel = door.center - w.a;
      const double s = rel.dot(along);
      const double off = std::abs(rel.x() * along.y() - rel.y() * along.x());
      if (off < 1e-9 && s > 0 && s < length) {
        gaps.emplace_back(s - 0.5 * door.width_m, s + 0.5 * door.width_m);
      }
    }
    std::sort(gaps.begin(), gaps.end());
    double start = 0.0;
    for (const auto& [g0, g1] : gaps) {
      if (g0 > start) pieces.push_back({w.a + along * start, w.a + along * g0, w.thickness_m});
      start = g1;
    }
    if (start < length) pieces.push_back({w.a + along * start, w.b, w.thickness_m});
  }
  return pieces;
}

// The ways the robot must keep: from each doorway straight to the middle of both its rooms.
// Furniture and clutter keep clear of them, so every room stays reachable.
using Corridor = std::pair<Eigen::Vector2d, Eigen::Vector2d>;

std::vector<Corridor> doorwayCorridors(const Scene& scene) {
  std::vector<Corridor> corridors;
  for (const Doorway& d : scene.doorways) {
    const Eigen::Vector2d normal(-d.along.y(), d.along.x());
    for (const double side : {-1.0, 1.0}) {
      const int room = scene.roomAt(d.center + normal * side * 0.2);
      if (room >= 0) {
        corridors.emplace_back(d.center,
                               scene.rooms[static_cast<std::size_t>(room)].bounds.center());
      }
    }
  }
  return corridors;
}

// Whether a footprint comes closer than `clearance` to any corridor's centre line.
bool blocksCorridor(const OrientedBox& box, const std::vector<Corridor>& corridors,
                    double clearance) {
  for (const auto& [a, b] : corridors) {
    const double length = (b - a).norm();
    const int steps = std::max(1, static_cast<int>(length / 0.05));
    for (int i = 0; i <= steps; ++i) {
      if (box.distanceXY(a + (b - a) * (static_cast<double>(i) / steps)) < clearance) return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------- furniture

class Furnisher {
 public:
  Furnisher(Scene& scene, const HomeOptions& o, Rng& rng)
      : scene_(scene), o_(o), rng_(rng), corridors_(doorwayCorridors(scene)) {}

  void furnish() {
    for (const Room& room : scene_.rooms) {
      const double area = room.area();
      const int against_wall = area < 8.0 ? 1 : static_cast<int>(rng_.integer(1, 2));
      for (int i = 0; i < against_wall; ++i) placeAgainstWall(room, area);
      if (area > 9.0 && rng_.bernoulli(0.5)) placeTableSet(room);
    }
  }

 private:
  bool fits(const Room& room, const OrientedBox& extent) const {
    const double inset = 0.5 * o_.wall_thickness_m + 0.01;
    for (const auto& p : extent.footprint()) {
      if (p.x() < room.bounds.min().x() + inset || p.x() > room.bounds.max().x() - inset ||
          p.y() < room.bounds.min().y() + inset || p.y() > room.bounds.max().y() - inset) {
        return false;
      }
    }
    for (const Doorway& d : scene_.doorways) {
      if (extent.distanceXY(d.center) < 0.5 * d.width_m + 0.6) return false;
    }
    for (const Furniture& f : scene_.furniture) {
      if (footprintsOverlap(f.extent, extent, 0.25)) return false;  // leaves 0.5 m to pass
    }
    return !blocksCorridor(extent, corridors_, kCorridorClearance);
  }

  void placeAgainstWall(const Room& room, double area) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double weights[3] = {0.35, area > 9.0 ? 0.25 : 0.0, 0.4};
      const auto type = static_cast<FurnitureType>(rng_.weighted(weights));
      double length = 0, width = 0, height = 0;
      bool perpendicular = false;
      switch (type) {
        case FurnitureType::kSofa:
          length = rng_.uniform(1.6, 2.2), width = rng_.uniform(0.8, 0.95);
          height = rng_.uniform(0.8, 0.9);
          break;
        case FurnitureType::kBed:
          length = rng_.uniform(1.9, 2.1), width = rng_.uniform(0.9, 1.6);
          height = rng_.uniform(0.45, 0.6);
          perpendicular = true;  // head against the wall
          break;
        default:
          length = rng_.uniform(0.4, 1.2), width = rng_.uniform(0.35, 0.6);
          height = rng_.uniform(0.8, 2.0);
          break;
      }
      const int side = static_cast<int>(rng_.integer(0, 3));  // 0 south, 1 east, 2 north, 3 west
      const double yaw_wall = side * kPi / 2;                 // direction along the wall
      const Eigen::Vector2d along = direction(yaw_wall);
      const Eigen::Vector2d inward = direction(yaw_wall + kPi / 2);
      const double extent_along = perpendicular ? width : length;
      const double extent_in = perpendicular ? length : width;
      const Eigen::Vector2d corner_a[4] = {room.bounds.corner(Eigen::AlignedBox2d::BottomLeft),
                                           room.bounds.corner(Eigen::AlignedBox2d::BottomRight),
                                           room.bounds.corner(Eigen::AlignedBox2d::TopRight),
                                           room.bounds.corner(Eigen::AlignedBox2d::TopLeft)};
      const double wall_length = side % 2 == 0 ? room.bounds.sizes().x() : room.bounds.sizes().y();
      if (extent_along + 0.2 > wall_length) continue;
      const double s = rng_.uniform(0.1 + extent_along / 2, wall_length - 0.1 - extent_along / 2);
      const Eigen::Vector2d center =
          corner_a[side] + along * s + inward * (0.5 * o_.wall_thickness_m + 0.02 + extent_in / 2);
      OrientedBox extent =
          makeBox(center, perpendicular ? yaw_wall + kPi / 2 : yaw_wall, length, width, 0, height);
      if (!fits(room, extent)) continue;
      scene_.furniture.push_back({type, room.id, extent, {extent}});
      return;
    }
  }

  static std::vector<OrientedBox> legs(const OrientedBox& top, double leg_m, double height) {
    std::vector<OrientedBox> parts;
    const Eigen::Vector2d ux = direction(top.yaw);
    const Eigen::Vector2d uy = direction(top.yaw + kPi / 2);
    for (const int sx : {-1, 1}) {
      for (const int sy : {-1, 1}) {
        const Eigen::Vector2d c = top.center_xy + ux * sx * (top.half_extent.x() - leg_m) +
                                  uy * sy * (top.half_extent.y() - leg_m);
        parts.push_back(makeBox(c, top.yaw, leg_m, leg_m, 0, height));
      }
    }
    return parts;
  }

  void placeTableSet(const Room& room) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double length = rng_.uniform(1.0, 1.6);
      const double width = rng_.uniform(0.7, 0.9);
      const double height = rng_.uniform(0.72, 0.76);
      const double yaw = rng_.bernoulli(0.5) ? 0.0 : kPi / 2;
      const double margin = 0.5 * length + 0.8;
      const Eigen::Vector2d lo = room.bounds.min().array() + margin;
      const Eigen::Vector2d hi = room.bounds.max().array() - margin;
      if ((hi - lo).minCoeff() <= 0) return;
      const Eigen::Vector2d center(rng_.uniform(lo.x(), hi.x()), rng_.uniform(lo.y(), hi.y()));
      const OrientedBox table = makeBox(center, yaw, length, width, 0, height);
      // The set's extent covers the chairs around the table.
      const OrientedBox set = makeBox(center, yaw, length + 1.2, width + 1.2, 0, height);
      if (!fits(room, set)) continue;
      Furniture t{FurnitureType::kTable, room.id, table, legs(table, 0.05, height - 0.04)};
      t.parts.push_back(makeBox(center, yaw, length, width, height - 0.04, height));
      std::vector<Furniture> chairs;
      const int n_chairs = static_cast<int>(rng_.integer(2, 4));
      for (int k = 0; k < n_chairs; ++k) {
        // Chairs stand at the long sides, facing the table.
        const int side = k % 2 == 0 ? 1 : -1;
        const double offset_along = (k / 2 == 0 ? -0.25 : 0.25) * length;
        const double chair = rng_.uniform(0.42, 0.48);
        const Eigen::Vector2d ux = direction(yaw);
        const Eigen::Vector2d uy = direction(yaw + kPi / 2);
        const Eigen::Vector2d c =
            center + ux * offset_along + uy * side * (0.5 * width + 0.15 + 0.5 * chair);
        const double facing = yaw + (side > 0 ? -kPi / 2 : kPi / 2);
        const OrientedBox seat_box = makeBox(c, facing, chair, chair, 0, 0.9);
        Furniture f{FurnitureType::kChair, room.id, seat_box, legs(seat_box, 0.035, 0.42)};
        f.parts.push_back(makeBox(c, facing, chair, chair, 0.42, 0.45));
        const Eigen::Vector2d back = c - direction(facing) * (0.5 * chair - 0.015);
        f.parts.push_back(makeBox(back, facing, 0.03, chair, 0.45, 0.9));
        chairs.push_back(std::move(f));
      }
      scene_.furniture.push_back(std::move(t));
      for (auto& c : chairs) scene_.furniture.push_back(std::move(c));
      return;
    }
  }

  static constexpr double kCorridorClearance = 0.35;

  Scene& scene_;
  const HomeOptions& o_;
  Rng& rng_;
  std::vector<Corridor> corridors_;
};

// ---------------------------------------------------------------- clutter

class Clutterer {
 public:
  Clutterer(Scene& scene, const HomeOptions& o, ClutterLevel level, Rng& rng)
      : scene_(scene), o_(o), level_(levelSettings(level)), rng_(rng) {
    const double density = o.density_per_m2 > 0 ? o.density_per_m2 : defaultDensity(level);
    target_ =
        static_cast<int>(std::lround(density * scene.freeFloorArea() * rng.uniform(0.85, 1.15)));
    target_ = std::max(target_, 1);
    std::array<double, kObjectClassCount> w{};
    for (std::size_t i = 0; i < kObjectClassCount; ++i) w[i] = classSpecs()[i].frequency;
    weights_ = w;
    corridors_ = doorwayCorridors(scene);
  }

  void scatter() {
    for (int attempt = 0; attempt < target_ * 80 && placed() < target_; ++attempt) {
      const auto c = static_cast<ObjectClass>(rng_.weighted(weights_));
      if (c == ObjectClass::kRobotDock && has_dock_) continue;
      if (rng_.bernoulli(level_.group_probability) && placeGroup(c)) continue;
      const auto anchor = randomFloorPoint();
      if (anchor) tryPlace(c, *anchor, rng_.uniform(0, 2 * kPi), -1);
    }
  }

  void placeFalsePositiveSites() {
    const int n = static_cast<int>(rng_.integer(0, o_.false_positive_sites_max));
    const ObjectClass looks[5] = {ObjectClass::kTowel, ObjectClass::kClothing,
                                  ObjectClass::kPetWaste, ObjectClass::kSock, ObjectClass::kCable};
    for (int attempt = 0; attempt < 50 && static_cast<int>(scene_.false_positive_sites.size()) < n;
         ++attempt) {
      const auto p = randomFloorPoint();
      if (!p) continue;
      const double side = rng_.uniform(0.2, 0.45);
      const OrientedBox box =
          makeBox(*p, rng_.uniform(0, kPi), side, side * rng_.uniform(0.6, 1.0), 0.0, 0.004);
      const int room = scene_.roomAt(*p);
      if (room < 0 || !free(box, 0.05, scene_.rooms[static_cast<std::size_t>(room)])) continue;
      scene_.false_positive_sites.push_back(
          {static_cast<int>(scene_.false_positive_sites.size()), looks[rng_.integer(0, 4)], box});
    }
  }

 private:
  int placed() const { return static_cast<int>(scene_.objects.size()); }

  // A floor point where clutter tends to gather: most often along a wall or beside furniture
  // (which also keeps the middle of rooms passable), otherwise anywhere.
  std::optional<Eigen::Vector2d> randomFloorPoint() {
    std::vector<double> areas;
    for (const Room& r : scene_.rooms) areas.push_back(r.area());
    const Room& room = scene_.rooms[rng_.weighted(areas)];
    if (rng_.bernoulli(0.6)) {
      std::vector<const Furniture*> nearby;
      for (const Furniture& f : scene_.furniture) {
        if (f.room == room.id && !f.onLegs()) nearby.push_back(&f);
      }
      if (!nearby.empty() && rng_.bernoulli(0.4)) {
        const Furniture& f = *nearby[static_cast<std::size_t>(
            rng_.integer(0, static_cast<std::int64_t>(nearby.size()) - 1))];
        return near(f.extent.center_xy, f.extent.radiusXY() * rng_.uniform(0.7, 1.0), 0.1, 0.4);
      }
      const int side = static_cast<int>(rng_.integer(0, 3));
      const double off = rng_.uniform(0.15, 0.5);
      const Eigen::Vector2d lo = room.bounds.min();
      const Eigen::Vector2d hi = room.bounds.max();
      switch (side) {
        case 0:
          return Eigen::Vector2d(rng_.uniform(lo.x() + off, hi.x() - off), lo.y() + off);
        case 1:
          return Eigen::Vector2d(hi.x() - off, rng_.uniform(lo.y() + off, hi.y() - off));
        case 2:
          return Eigen::Vector2d(rng_.uniform(lo.x() + off, hi.x() - off), hi.y() - off);
        default:
          return Eigen::Vector2d(lo.x() + off, rng_.uniform(lo.y() + off, hi.y() - off));
      }
    }
    const double m = 0.2;
    const Eigen::Vector2d lo = room.bounds.min().array() + m;
    const Eigen::Vector2d hi = room.bounds.max().array() - m;
    if ((hi - lo).minCoeff() <= 0) return std::nullopt;
    return Eigen::Vector2d(rng_.uniform(lo.x(), hi.x()), rng_.uniform(lo.y(), hi.y()));
  }

  // Whether a footprint lies inside `room`, clear of walls, doorways, furniture and objects.
  bool free(const OrientedBox& box, double gap, const Room& room) const {
    const double inset = 0.5 * o_.wall_thickness_m + 0.02;
    for (const auto& p : box.footprint()) {
      if (p.x() < room.bounds.min().x() + inset || p.x() > room.bounds.max().x() - inset ||
          p.y() < room.bounds.min().y() + inset || p.y() > room.bounds.max().y() - inset) {
        return false;
      }
    }
    for (const Doorway& d : scene_.doorways) {
      if (box.distanceXY(d.center) < 0.5 * d.width_m + 0.15) return false;
    }
    for (const Furniture& f : scene_.furniture) {
      if (!f.onLegs()) {
        if (footprintsOverlap(f.extent, box, 0.01)) return false;
        continue;
      }
      for (const OrientedBox& part : f.parts) {
        if (part.z_min == 0.0 && footprintsOverlap(part, box, 0.01)) return false;  // legs
      }
    }
    for (const SceneObject& other : scene_.objects) {
      for (const OrientedBox& part : other.parts) {
        if (footprintsOverlap(part, box, 0.5 * gap)) return false;
      }
    }
    for (const FalsePositiveSite& site : scene_.false_positive_sites) {
      if (footprintsOverlap(site.extent, box, 0.02)) return false;
    }
    // Keep the way from each doorway to the middle of its rooms open for the robot.
    return !blocksCorridor(box, corridors_, kCorridorHalfWidth);
  }

  std::vector<OrientedBox> shape(ObjectClass c, const Eigen::Vector2d& at, double yaw,
                                 OrientedBox& extent) {
    const ClassSpec& spec = classSpec(c);
    Eigen::Vector3d size;
    for (int i = 0; i < 3; ++i) size[i] = rng_.uniform(spec.size_min[i], spec.size_max[i]);
    if (c == ObjectClass::kPetBowl) size.y() = size.x();  // round bowls: a square footprint
    if (c != ObjectClass::kCable) {
      extent = makeBox(at, yaw, size.x(), size.y(), 0.0, size.z());
      return {extent};
    }
    // A cable: 3–5 thin straight pieces, each turning a little from the last.
    const int pieces = static_cast<int>(rng_.integer(3, 5));
    const double piece = size.x() / pieces;
    std::vector<OrientedBox> parts;
    Eigen::Vector2d start = at;
    double heading = yaw;
    for (int i = 0; i < pieces; ++i) {
      if (i > 0) heading += rng_.normal(0.0, 0.5);
      const Eigen::Vector2d end = start + direction(heading) * piece;
      parts.push_back(
          makeBox(0.5 * (start + end), heading, piece + size.y(), size.y(), 0, size.z()));
      start = end;
    }
    const Eigen::Vector2d chord = start - at;
    const double chord_yaw = std::atan2(chord.y(), chord.x());
    double lateral = 0.0;
    for (const auto& p : parts) {
      for (const auto& corner : p.footprint()) {
        const Eigen::Vector2d rel = corner - 0.5 * (at + start);
        lateral = std::max(
            lateral, std::abs(-std::sin(chord_yaw) * rel.x() + std::cos(chord_yaw) * rel.y()));
      }
    }
    extent = makeBox(0.5 * (at + start), chord_yaw, size.x(), 2.0 * lateral, 0.0, size.z());
    return parts;
  }

  bool tryPlace(ObjectClass c, const Eigen::Vector2d& at, double yaw, int group) {
    const int room = scene_.roomAt(at);
    if (room < 0) return false;
    OrientedBox extent;
    std::vector<OrientedBox> parts = shape(c, at, yaw, extent);
    for (const auto& p : parts) {
      if (!free(p, level_.min_gap_m, scene_.rooms[static_cast<std::size_t>(room)])) return false;
      if (scene_.roomAt(p.center_xy) != room) return false;
    }
    SceneObject object;
    object.id = ObjectId(placed());
    object.object_class = c;
    object.room = room;
    object.extent = extent;
    object.parts = std::move(parts);
    object.group = group;
    scene_.objects.push_back(std::move(object));
    if (c == ObjectClass::kRobotDock) has_dock_ = true;
    return true;
  }

  // Near `center`, `gap_min`–`gap_max` beyond a radius, in a random direction.
  Eigen::Vector2d near(const Eigen::Vector2d& center, double radius, double gap_min,
                       double gap_max) {
    return center + direction(rng_.uniform(0, 2 * kPi)) * (radius + rng_.uniform(gap_min, gap_max));
  }

  bool placeGroup(ObjectClass c) {
    const int group = next_group_;
    const std::size_t first = scene_.objects.size();
    switch (c) {
      case ObjectClass::kShoe:
      case ObjectClass::kSlipper: {
        // A pair, side by side, by a doorway (or anywhere in a one-room home).
        std::optional<Eigen::Vector2d> at;
        if (!scene_.doorways.empty()) {
          const Doorway& d =
              scene_
                  .doorways[rng_.integer(0, static_cast<std::int64_t>(scene_.doorways.size()) - 1)];
          const Eigen::Vector2d normal(-d.along.y(), d.along.x());
          at = d.center + normal * (rng_.bernoulli(0.5) ? 1.0 : -1.0) * rng_.uniform(0.45, 1.1) +
               d.along * rng_.uniform(-0.7, 0.7);
        } else {
          at = randomFloorPoint();
        }
        if (!at) return false;
        const double yaw = rng_.uniform(0, 2 * kPi);
        if (!tryPlace(c, *at, yaw, group)) return false;
        const Eigen::Vector2d side = direction(yaw + kPi / 2) * rng_.uniform(0.12, 0.2);
        tryPlace(c, *at + side, yaw + rng_.normal(0, 0.15), group);
        break;
      }
      case ObjectClass::kClothing:
      case ObjectClass::kToy:
      case ObjectClass::kPowerStrip: {
        // Clothing with socks beside it, a heap of toys, a power strip with its cables.
        const auto at = randomFloorPoint();
        if (!at || !tryPlace(c, *at, rng_.uniform(0, 2 * kPi), group)) return false;
        const ObjectClass companion = c == ObjectClass::kClothing ? ObjectClass::kSock
                                      : c == ObjectClass::kToy    ? ObjectClass::kToy
                                                                  : ObjectClass::kCable;
        const int extra = static_cast<int>(rng_.integer(1, c == ObjectClass::kToy ? 3 : 2));
        for (int i = 0; i < extra && placed() < target_; ++i) {
          const SceneObject& anchor = scene_.objects[first];
          for (int attempt = 0; attempt < 6; ++attempt) {
            if (tryPlace(companion,
                         near(anchor.extent.center_xy, anchor.extent.radiusXY(), 0.1, 0.3),
                         rng_.uniform(0, 2 * kPi), group)) {
              break;
            }
          }
        }
        break;
      }
      default:
        return false;
    }
    if (scene_.objects.size() - first < 2) {
      for (std::size_t i = first; i < scene_.objects.size(); ++i) scene_.objects[i].group = -1;
    } else {
      ++next_group_;
    }
    return scene_.objects.size() > first;
  }

  static constexpr double kCorridorHalfWidth = 0.3;

  Scene& scene_;
  const HomeOptions& o_;
  Level level_;
  Rng& rng_;
  std::vector<Corridor> corridors_;
  int target_ = 0;
  std::array<double, kObjectClassCount> weights_{};
  bool has_dock_ = false;
  int next_group_ = 0;
};

}  // namespace

std::string_view toString(ClutterLevel level) {
  switch (level) {
    case ClutterLevel::kSparse:
      return "sparse";
    case ClutterLevel::kNormal:
      return "normal";
    case ClutterLevel::kCluttered:
      return "cluttered";
    case ClutterLevel::kMixed:
      return "mixed";
  }
  return "normal";
}

std::optional<ClutterLevel> parseClutterLevel(std::string_view text) {
  for (const auto level : {ClutterLevel::kSparse, ClutterLevel::kNormal, ClutterLevel::kCluttered,
                           ClutterLevel::kMixed}) {
    if (toString(level) == text) return level;
  }
  return std::nullopt;
}

double defaultDensity(ClutterLevel level) {
  switch (level) {
    case ClutterLevel::kSparse:
      return 0.25;
    case ClutterLevel::kCluttered:
      return 1.2;
    default:
      return 0.6;
  }
}

void HomeOptions::validate() const {
  using io::formatDouble;
  if (min_rooms < 1 || max_rooms > 6 || min_rooms > max_rooms) {
    throw OptionError("rooms", "must satisfy 1 <= min_rooms <= max_rooms <= 6",
                      std::to_string(min_rooms) + ".." + std::to_string(max_rooms));
  }
  if (!(min_room_side_m >= 1.5) || !(min_room_side_m <= 10.0)) {
    throw OptionError("min_room_side_m", "must be in [1.5, 10]", formatDouble(min_room_side_m));
  }
  if (!(room_area_min_m2 >= min_room_side_m * min_room_side_m) ||
      !(room_area_max_m2 >= room_area_min_m2) || !(room_area_max_m2 <= 200.0)) {
    throw OptionError("room_area_m2", "needs min_room_side² <= min <= max <= 200",
                      formatDouble(room_area_min_m2) + ".." + formatDouble(room_area_max_m2));
  }
  if (!std::isfinite(density_per_m2) || density_per_m2 > 5.0) {
    throw OptionError("density_per_m2",
                      "must be at most 5 objects per m² (<= 0: the level's default)",
                      formatDouble(density_per_m2));
  }
  if (false_positive_sites_max < 0 || false_positive_sites_max > 20) {
    throw OptionError("false_positive_sites_max", "must be in [0, 20]",
                      std::to_string(false_positive_sites_max));
  }
  if (!(wall_height_m > 0.5) || !(wall_thickness_m > 0.0) || !(wall_thickness_m < 0.5)) {
    throw OptionError("wall", "height must exceed 0.5 m and thickness lie in (0, 0.5) m",
                      formatDouble(wall_height_m) + ", " + formatDouble(wall_thickness_m));
  }
  if (!(doorway_width_m >= 0.6) || !(doorway_width_m <= min_room_side_m - 0.6)) {
    throw OptionError("doorway_width_m", "must be in [0.6, min_room_side_m - 0.6]",
                      formatDouble(doorway_width_m));
  }
}

Scene generateHome(const HomeOptions& options, Rng& rng) {
  options.validate();
  ClutterLevel level = options.clutter;
  if (level == ClutterLevel::kMixed) {
    const double weights[3] = {0.2, 0.4, 0.4};
    level = static_cast<ClutterLevel>(rng.weighted(weights));
  }
  const FloorPlan plan = splitFloorPlan(options, rng);
  Scene scene;
  scene.wall_height_m = options.wall_height_m;
  for (std::size_t i = 0; i < plan.rooms.size(); ++i) {
    scene.rooms.push_back({static_cast<int>(i), plan.rooms[i]});
    scene.bounds.extend(plan.rooms[i]);
  }
  scene.doorways = plan.doorways;
  scene.walls = cutDoorways(plan.walls, plan.doorways);
  Furnisher(scene, options, rng).furnish();
  Clutterer clutter(scene, options, level, rng);
  clutter.placeFalsePositiveSites();
  clutter.scatter();
  return scene;
}

}  // namespace voxmatch::sim
