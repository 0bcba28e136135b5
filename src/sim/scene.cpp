#include "voxmatch/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxmatch::sim {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

int orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double v = cross(b - a, c - a);
  if (v > 1e-12) return 1;
  if (v < -1e-12) return -1;
  return 0;
}

bool onSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) - 1e-12 <= p.x() && p.x() <= std::max(a.x(), b.x()) + 1e-12 &&
         std::min(a.y(), b.y()) - 1e-12 <= p.y() && p.y() <= std::max(a.y(), b.y()) + 1e-12;
}

}  // namespace

std::array<Eigen::Vector2d, 4> OrientedBox::footprint() const {
  const Eigen::Vector2d ux(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d uy(-ux.y(), ux.x());
  const Eigen::Vector2d ex = ux * half_extent.x();
  const Eigen::Vector2d ey = uy * half_extent.y();
  return {center_xy - ex - ey, center_xy + ex - ey, center_xy + ex + ey, center_xy - ex + ey};
}

Eigen::Vector2d OrientedBox::toLocal(const Eigen::Vector2d& p_xy) const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const Eigen::Vector2d d = p_xy - center_xy;
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

double OrientedBox::distanceXY(const Eigen::Vector2d& p_xy) const {
  const Eigen::Vector2d local = toLocal(p_xy);
  const double dx = std::max(std::abs(local.x()) - half_extent.x(), 0.0);
  const double dy = std::max(std::abs(local.y()) - half_extent.y(), 0.0);
  return std::hypot(dx, dy);
}

std::optional<double> OrientedBox::intersect(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction, double t_max) const {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  const Eigen::Vector2d d_xy = origin.head<2>() - center_xy;
  const double o[3] = {c * d_xy.x() + s * d_xy.y(), -s * d_xy.x() + c * d_xy.y(),
                       origin.z() - 0.5 * (z_min + z_max)};
  const double v[3] = {c * direction.x() + s * direction.y(),
                       -s * direction.x() + c * direction.y(), direction.z()};
  const double h[3] = {half_extent.x(), half_extent.y(), 0.5 * (z_max - z_min)};
  double t0 = 0.0;
  double t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) < 1e-15) {
      if (std::abs(o[i]) > h[i]) return std::nullopt;
      continue;
    }
    double a = (-h[i] - o[i]) / v[i];
    double b = (h[i] - o[i]) / v[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return std::nullopt;
  }
  if (t0 <= 0.0) return std::nullopt;  // starts inside (or touches at the origin)
  return t0;
}

bool footprintsOverlap(const OrientedBox& a, const OrientedBox& b, double margin) {
  const auto pa = a.footprint();
  const auto pb = b.footprint();
  const Eigen::Vector2d axes[4] = {{std::cos(a.yaw), std::sin(a.yaw)},
                                   {-std::sin(a.yaw), std::cos(a.yaw)},
                                   {std::cos(b.yaw), std::sin(b.yaw)},
                                   {-std::sin(b.yaw), std::cos(b.yaw)}};
  for (const auto& axis : axes) {
    double amin = std::numeric_limits<double>::max(), amax = -amin;
    double bmin = amin, bmax = -amin;
    for (const auto& p : pa) {
      amin = std::min(amin, p.dot(axis));
      amax = std::max(amax, p.dot(axis));
    }
    for (const auto& p : pb) {
      bmin = std::min(bmin, p.dot(axis));
      bmax = std::max(bmax, p.dot(axis));
    }
    if (amax + margin < bmin - margin || bmax + margin < amin - margin) return false;
  }
  return true;
}

bool segmentsIntersect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& q0, const Eigen::Vector2d& q1) {
  const int o1 = orientation(p0, p1, q0);
  const int o2 = orientation(p0, p1, q1);
  const int o3 = orientation(q0, q1, p0);
  const int o4 = orientation(q0, q1, p1);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && onSegment(p0, p1, q0)) || (o2 == 0 && onSegment(p0, p1, q1)) ||
         (o3 == 0 && onSegment(q0, q1, p0)) || (o4 == 0 && onSegment(q0, q1, p1));
}

std::string_view toString(ObjectClass c) {
  static constexpr std::array<std::string_view, kObjectClassCount> kNames = {
      "cable",     "sock",       "shoe", "slipper",  "clothing", "towel",
      "pet_waste", "robot_dock", "toy",  "pet_bowl", "bag",      "power_strip"};
  return kNames[static_cast<std::size_t>(c)];
}

std::optional<ObjectClass> parseObjectClass(std::string_view text) {
  for (std::size_t i = 0; i < kObjectClassCount; ++i) {
    const auto c = static_cast<ObjectClass>(i);
    if (toString(c) == text) return c;
  }
  return std::nullopt;
}

const std::array<ClassSpec, kObjectClassCount>& classSpecs() {
  using C = ObjectClass;
  using V = Eigen::Vector3d;
  // Sizes of everyday items (metres); frequencies follow what a vacuum meets most: socks,
  // toys, cables and shoes. Confusions pair look-alikes.
  static const std::array<ClassSpec, kObjectClassCount> kSpecs = {{
      {C::kCable, 0.12, V(0.5, 0.010, 0.010), V(1.5, 0.016, 0.016), {C::kPowerStrip}},
      {C::kSock, 0.14, V(0.15, 0.07, 0.02), V(0.25, 0.10, 0.04), {C::kClothing, C::kSlipper}},
      {C::kShoe, 0.12, V(0.24, 0.09, 0.08), V(0.31, 0.12, 0.12), {C::kSlipper}},
      {C::kSlipper, 0.07, V(0.24, 0.09, 0.04), V(0.30, 0.12, 0.07), {C::kShoe, C::kSock}},
      {C::kClothing, 0.10, V(0.30, 0.25, 0.03), V(0.60, 0.50, 0.10), {C::kTowel, C::kBag}},
      {C::kTowel, 0.05, V(0.40, 0.30, 0.01), V(0.80, 0.50, 0.03), {C::kClothing}},
      {C::kPetWaste, 0.04, V(0.05, 0.03, 0.02), V(0.12, 0.06, 0.05), {C::kToy}},
      {C::kRobotDock, 0.03, V(0.30, 0.12, 0.09), V(0.38, 0.16, 0.12), {C::kBag}},
      {C::kToy, 0.13, V(0.06, 0.05, 0.05), V(0.30, 0.20, 0.20), {C::kPetWaste, C::kPetBowl}},
      {C::kPetBowl, 0.05, V(0.15, 0.15, 0.05), V(0.25, 0.25, 0.08), {C::kToy}},
      {C::kBag, 0.07, V(0.30, 0.15, 0.25), V(0.50, 0.30, 0.45), {C::kClothing}},
      {C::kPowerStrip, 0.08, V(0.25, 0.05, 0.03), V(0.40, 0.07, 0.04), {C::kCable}},
  }};
  return kSpecs;
}

const ClassSpec& classSpec(ObjectClass c) { return classSpecs()[static_cast<std::size_t>(c)]; }

OrientedBox Wall::box(double height_m) const {
  OrientedBox box;
  box.center_xy = 0.5 * (a + b);
  const Eigen::Vector2d d = b - a;
  box.yaw = std::atan2(d.y(), d.x());
  box.half_extent = Eigen::Vector2d(0.5 * d.norm() + 0.5 * thickness_m, 0.5 * thickness_m);
  box.z_min = 0.0;
  box.z_max = height_m;
  return box;
}

std::string_view toString(FurnitureType t) {
  switch (t) {
    case FurnitureType::kSofa:
      return "sofa";
    case FurnitureType::kBed:
      return "bed";
    case FurnitureType::kCabinet:
      return "cabinet";
    case FurnitureType::kTable:
      return "table";
    case FurnitureType::kChair:
      return "chair";
  }
  return "cabinet";
}

double Scene::freeFloorArea() const {
  double area = 0.0;
  for (const Room& r : rooms) area += r.area();
  for (const Furniture& f : furniture) {
    if (!f.onLegs()) area -= 4.0 * f.extent.half_extent.x() * f.extent.half_extent.y();
  }
  return std::max(area, 0.0);
}

int Scene::roomAt(const Eigen::Vector2d& p_xy) const {
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    if (rooms[i].bounds.contains(p_xy)) return static_cast<int>(i);
  }
  return -1;
}

bool Scene::wallBetween(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  for (const Wall& w : walls) {
    if (segmentsIntersect(a, b, w.a, w.b)) return true;
  }
  return false;
}

}  // namespace voxmatch::sim
