#pragma once
// A simulated home: rooms, walls with doorways, furniture and clutter objects, in the world
// frame (x, y on the floor, z up, floor at z = 0, metres).

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "voxmatch/core/ids.hpp"

namespace voxmatch::sim {

/// A box resting on or above the floor, turned by `yaw` (radians, about +z) around its centre.
struct OrientedBox {
  Eigen::Vector2d center_xy = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  /// Half sizes along the box's own x (length) and y (width), metres.
  Eigen::Vector2d half_extent = Eigen::Vector2d::Zero();
  double z_min = 0.0;
  double z_max = 0.0;

  /// The four floor corners, counter-clockwise.
  [[nodiscard]] std::array<Eigen::Vector2d, 4> footprint() const;
  /// A world point in the box's own frame (x along its length, y along its width).
  [[nodiscard]] Eigen::Vector2d toLocal(const Eigen::Vector2d& p_xy) const;
  /// Distance in the floor plane from a point to the footprint (0 inside).
  [[nodiscard]] double distanceXY(const Eigen::Vector2d& p_xy) const;
  /// Smallest t in (0, t_max) where origin + t · direction enters the box (slab method);
  /// std::nullopt when the ray misses it in that interval or starts inside.
  [[nodiscard]] std::optional<double> intersect(const Eigen::Vector3d& origin,
                                                const Eigen::Vector3d& direction,
                                                double t_max) const;
  /// Radius of the footprint's circumscribed circle.
  [[nodiscard]] double radiusXY() const { return half_extent.norm(); }
};

/// Whether two footprints overlap once each is grown by `margin` (separating-axis test).
[[nodiscard]] bool footprintsOverlap(const OrientedBox& a, const OrientedBox& b, double margin);

/// Whether the open segments p0–p1 and q0–q1 cross (touching endpoints count).
[[nodiscard]] bool segmentsIntersect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                                     const Eigen::Vector2d& q0, const Eigen::Vector2d& q1);

/// The 12 clutter classes of the paper's robot-vacuum data.
enum class ObjectClass {
  kCable,
  kSock,
  kShoe,
  kSlipper,
  kClothing,
  kTowel,
  kPetWaste,
  kRobotDock,
  kToy,
  kPetBowl,
  kBag,
  kPowerStrip,
};
inline constexpr std::size_t kObjectClassCount = 12;

/// Label spelling: cable, sock, shoe, slipper, clothing, towel, pet_waste, robot_dock, toy,
/// pet_bowl, bag, power_strip.
[[nodiscard]] std::string_view toString(ObjectClass c);
[[nodiscard]] std::optional<ObjectClass> parseObjectClass(std::string_view text);

/// How a class is drawn: size ranges (length ≥ width, metres), how often it occurs, and the
/// classes a detector confuses it with.
struct ClassSpec {
  ObjectClass object_class;
  double frequency;          ///< relative weight among the 12
  Eigen::Vector3d size_min;  ///< length, width, height
  Eigen::Vector3d size_max;
  std::vector<ObjectClass> confused_with;
};
[[nodiscard]] const std::array<ClassSpec, kObjectClassCount>& classSpecs();
[[nodiscard]] const ClassSpec& classSpec(ObjectClass c);

/// A full-height wall piece (doorway gaps are already cut out), a line from a to b.
struct Wall {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  double thickness_m = 0.1;
  [[nodiscard]] OrientedBox box(double height_m) const;
};

struct Doorway {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d along = Eigen::Vector2d::UnitX();  ///< unit direction of its wall
  double width_m = 0.85;
};

struct Room {
  int id = 0;
  Eigen::AlignedBox2d bounds;
  [[nodiscard]] double area() const { return bounds.volume(); }
};

enum class FurnitureType { kSofa, kBed, kCabinet, kTable, kChair };
[[nodiscard]] std::string_view toString(FurnitureType t);

/// Furniture: its overall extent and the solid parts that block sight and motion (one box
/// for sofas, beds and cabinets; legs, top and back for tables and chairs, which the robot
/// drives under and the camera sees between).
struct Furniture {
  FurnitureType type = FurnitureType::kCabinet;
  int room = 0;
  OrientedBox extent;
  std::vector<OrientedBox> parts;
  [[nodiscard]] bool onLegs() const {
    return type == FurnitureType::kTable || type == FurnitureType::kChair;
  }
};

/// What a clutter object looks like when the home has real appearance (simulate
/// --appearance): an instance of the image set, by category and name (e.g. car, car3).
struct ObjectAppearance {
  std::string category;
  std::string instance;
};

/// A clutter object resting on the floor; cables are several thin boxes end to end.
struct SceneObject {
  ObjectId id;
  ObjectClass object_class = ObjectClass::kToy;
  int room = 0;
  /// The object's pose and size as one box (for cables: the straight line between its ends,
  /// with `length` the summed part lengths); what objects.csv reports.
  OrientedBox extent;
  std::vector<OrientedBox> parts;
  int group = -1;  ///< objects placed together (a pair of shoes, socks by clothing), or -1
  /// Set when the object shows an image-set instance: then its label is the category.
  std::optional<ObjectAppearance> appearance;
};

/// A place where the detector repeatedly fires on nothing (a rug pattern, a shadow): flat,
/// invisible as an occluder, detected with object_id -1.
struct FalsePositiveSite {
  int id = 0;
  ObjectClass looks_like = ObjectClass::kTowel;
  OrientedBox extent;
};

struct Scene {
  Eigen::AlignedBox2d bounds;
  double wall_height_m = 2.5;
  std::vector<Room> rooms;
  std::vector<Wall> walls;
  std::vector<Doorway> doorways;
  std::vector<Furniture> furniture;
  std::vector<SceneObject> objects;
  std::vector<FalsePositiveSite> false_positive_sites;

  /// Floor area of the rooms not under solid (legless) furniture, m².
  [[nodiscard]] double freeFloorArea() const;
  /// Index of the room containing a floor point, or -1.
  [[nodiscard]] int roomAt(const Eigen::Vector2d& p_xy) const;
  /// Whether the floor-plane segment a–b crosses a wall (walls are full height, so this
  /// decides line of sight between any two points below the ceiling).
  [[nodiscard]] bool wallBetween(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
};

}  // namespace voxmatch::sim
