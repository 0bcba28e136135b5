#include "voxmatch/mining/frustum.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace voxmatch::mining {

Frustum makeFrustum(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                    const Box& box_px) {
  const std::array<Eigen::Vector2d, 4> corners = {
      camera.undistort(Eigen::Vector2d(box_px.x_min, box_px.y_min)),
      camera.undistort(Eigen::Vector2d(box_px.x_max, box_px.y_min)),
      camera.undistort(Eigen::Vector2d(box_px.x_max, box_px.y_max)),
      camera.undistort(Eigen::Vector2d(box_px.x_min, box_px.y_max))};
  const Eigen::Matrix3d k_inverse = camera.K.inverse();
  std::array<Eigen::Vector3d, 4> rays;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    rays[i] = world_from_camera.linear() * (k_inverse * corners[i].homogeneous());
    centre += rays[i];
  }
  Frustum f;
  f.eye = world_from_camera.translation();
  f.rays = rays;
  for (std::size_t i = 0; i < 4; ++i) {
    Eigen::Vector3d n = rays[i].cross(rays[(i + 1) % 4]);
    if (n.dot(centre) < 0.0) n = -n;
    f.normals[i] = n;
  }
  return f;
}

namespace {

// The parameter t at which the ray through `corner` (an index into Frustum::rays) meets the
// floor z = floor_z_m, at eye + t · ray; nullopt unless the eye is above the floor and the ray
// descends.
std::optional<double> floorParameter(const Frustum& frustum, std::size_t corner, double floor_z_m) {
  const Eigen::Vector3d& ray = frustum.rays[corner];
  if (!(frustum.eye.z() > floor_z_m) || !(ray.z() < 0.0)) return std::nullopt;
  return (floor_z_m - frustum.eye.z()) / ray.z();
}

// Where the rays through the bottom-right and bottom-left corners meet the floor z = floor_z_m;
// nullopt unless both descend and the eye is above the floor.
std::optional<std::array<Eigen::Vector2d, 2>> floorContact(const Frustum& frustum,
                                                           double floor_z_m) {
  std::array<Eigen::Vector2d, 2> contact;
  for (std::size_t c = 0; c < 2; ++c) {
    const std::optional<double> t = floorParameter(frustum, 2 + c, floor_z_m);
    if (!t) return std::nullopt;
    contact[c] = (frustum.eye + *t * frustum.rays[2 + c]).head<2>();
  }
  return contact;
}

}  // namespace

void boundByFloorContact(Frustum& frustum, double floor_z_m, double object_depth_m,
                         std::optional<double> near_margin_m) {
  const Eigen::Vector3d& eye = frustum.eye;
  const std::optional<std::array<Eigen::Vector2d, 2>> found = floorContact(frustum, floor_z_m);
  if (!found) return;
  const std::array<Eigen::Vector2d, 2>& contact = *found;
  const Eigen::Vector2d along = contact[1] - contact[0];
  Eigen::Vector2d normal(-along.y(), along.x());
  if (!(normal.norm() > 1e-12)) {
    // A degenerate box (zero width): bound by the distance along the single bottom ray.
    normal = contact[0] - eye.head<2>();
    if (!(normal.norm() > 1e-12)) return;
  }
  normal.normalize();
  if (normal.dot(contact[0] - eye.head<2>()) < 0.0) normal = -normal;
  frustum.contact_normal = normal;
  frustum.contact_limit = normal.dot(contact[0]) + object_depth_m;
  if (near_margin_m) frustum.contact_near_limit = normal.dot(contact[0]) - *near_margin_m;
}

std::optional<double> heightAtFloorContact(const Frustum& frustum, double floor_z_m) {
  // rays: top-left, top-right, bottom-right, bottom-left; each top corner above its bottom one.
  constexpr std::array<std::pair<std::size_t, std::size_t>, 2> kSides = {{{0, 3}, {1, 2}}};
  double sum = 0.0;
  for (const auto& [top, bottom] : kSides) {
    const std::optional<double> t = floorParameter(frustum, bottom, floor_z_m);
    if (!t) return std::nullopt;
    const double distance = *t * frustum.rays[bottom].head<2>().norm();
    const Eigen::Vector3d& up = frustum.rays[top];
    const double horizontal = up.head<2>().norm();
    if (!(horizontal > 1e-12)) return std::nullopt;
    sum += frustum.eye.z() + up.z() * distance / horizontal - floor_z_m;
  }
  return sum / 2.0;
}

std::optional<Eigen::Vector2d> footprintCentreAtFloorContact(const Frustum& frustum,
                                                             double floor_z_m) {
  const std::optional<std::array<Eigen::Vector2d, 2>> contact = floorContact(frustum, floor_z_m);
  if (!contact) return std::nullopt;
  const Eigen::Vector2d middle = ((*contact)[0] + (*contact)[1]) / 2.0;
  const Eigen::Vector2d away = middle - frustum.eye.head<2>();
  if (!(away.norm() > 1e-12)) return middle;
  return Eigen::Vector2d(middle +
                         away.normalized() * (((*contact)[1] - (*contact)[0]).norm() / 2.0));
}

bool insideBounded(const Frustum& frustum, const FrustumBounds& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - frustum.eye;
  const double horizontal2 = d.x() * d.x() + d.y() * d.y();
  if (horizontal2 < b.near_m * b.near_m || horizontal2 > b.max_depth_m * b.max_depth_m)
    return false;
  if (frustum.contact_normal.dot(p.head<2>()) > frustum.contact_limit) return false;
  if (frustum.contact_normal.dot(p.head<2>()) < frustum.contact_near_limit) return false;
  if (b.floor_slab && (p.z() < b.floor_z_m || p.z() > b.floor_z_m + b.slab_height_m)) return false;
  for (const Eigen::Vector3d& n : frustum.normals) {
    if (n.dot(d) < 0.0) return false;
  }
  return true;
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Narrows the interval [lo, hi] of dy to where a · dy ≤ rhs. A NaN leaves it as it is (wider
// is always safe); a = 0 with rhs < 0 empties it.
void clipLinear(double a, double rhs, double& lo, double& hi) {
  if (a > 0.0) {
    const double t = rhs / a;
    if (t < hi) hi = t;
  } else if (a < 0.0) {
    const double t = rhs / a;
    if (t > lo) lo = t;
  } else if (a == 0.0 && rhs < 0.0) {
    lo = kInfinity;
    hi = -kInfinity;
  }
}

// Relative slack on every bound: a billion times the rounding of the column test's few
// operations, so the range holds every column the test can accept.
constexpr double kRelativeSlack = 1e-9;

}  // namespace

FrustumFootprint::FrustumFootprint(const Frustum& frustum, const FrustumBounds& b)
    : voxel_size_m_(b.voxel_size_m),
      eye_x_(frustum.eye.x()),
      eye_y_(frustum.eye.y()),
      far2_(b.max_depth_m * b.max_depth_m),
      disc_slack_(kRelativeSlack * b.max_depth_m) {
  const Eigen::Vector3d& e = frustum.eye;
  // |dx| and |dy| of the square's columns stay within max depth and two voxels.
  const double reach = b.max_depth_m + 2.0 * b.voxel_size_m;
  const auto add = [&](double a, double rhs, double rhs_per_dx) {
    if (!std::isnan(a)) constraints_[count_++] = {a, rhs, rhs_per_dx};
  };
  // The floor-contact band: near ≤ n_x (e_x + dx) + n_y (e_y + dy) ≤ limit.
  const Eigen::Vector2d& cn = frustum.contact_normal;
  const double across = cn.x() * e.x() + cn.y() * e.y();
  const double contact_slack =
      kRelativeSlack * (std::abs(cn.x()) * (std::abs(e.x()) + reach) +
                        std::abs(cn.y()) * (std::abs(e.y()) + reach) + 1.0);
  add(cn.y(), frustum.contact_limit - across + contact_slack, -cn.x());
  add(-cn.y(), across - frustum.contact_near_limit + contact_slack, cn.x());
  // Each plane bounds z by a line in dy, z = c0 + c0_per_dx dx + c1 dy, from below (n_z > 0)
  // or above (n_z < 0); a column has a z interval where every lower line is at most every
  // upper one. `scale` bounds the magnitude of the terms the column test adds up for the line.
  struct Line {
    double c0, c0_per_dx, c1, scale;
  };
  std::array<Line, 5> lower{}, upper{};
  std::size_t lowers = 0, uppers = 0;
  const auto [z_floor, z_ceiling] = columnZRange(frustum, b);
  lower[lowers++] = {z_floor, 0.0, 0.0, std::abs(z_floor)};
  upper[uppers++] = {z_ceiling, 0.0, 0.0, std::abs(z_ceiling)};
  for (const Eigen::Vector3d& n : frustum.normals) {
    if (n.z() == 0.0) {  // a vertical plane: n_x dx + n_y dy ≥ 0
      add(-n.y(), kRelativeSlack * ((std::abs(n.x()) + std::abs(n.y())) * reach + 1.0), n.x());
      continue;
    }
    const double per_dx = -n.x() / n.z();
    const double slope = -n.y() / n.z();
    const Line line{e.z(), per_dx, slope,
                    std::abs(e.z()) + (std::abs(per_dx) + std::abs(slope)) * reach};
    if (n.z() > 0.0) {
      lower[lowers++] = line;
    } else {
      upper[uppers++] = line;
    }
  }
  for (std::size_t l = 0; l < lowers; ++l) {
    for (std::size_t u = 0; u < uppers; ++u) {
      const double slack = kRelativeSlack * (lower[l].scale + upper[u].scale + 1.0);
      add(lower[l].c1 - upper[u].c1, upper[u].c0 - lower[l].c0 + slack,
          upper[u].c0_per_dx - lower[l].c0_per_dx);
    }
  }
}

std::pair<int, int> FrustumFootprint::columns(int i, int j_min, int j_max) const {
  const double dx = (i + 0.5) * voxel_size_m_ - eye_x_;
  // The depth disc's chord (the near bound is not convex and is left to the column test).
  const double chord2 = far2_ - dx * dx;
  if (chord2 < -kRelativeSlack * far2_) return {j_min, j_min - 1};
  const double reach = std::sqrt(std::max(chord2, 0.0)) + disc_slack_;
  double lo = -reach, hi = reach;  // dy = (j + ½) s − e_y
  for (std::size_t c = 0; c < count_; ++c) {
    const Constraint& k = constraints_[c];
    clipLinear(k.a, k.rhs + k.rhs_per_dx * dx, lo, hi);
  }
  if (!(lo <= hi)) return {j_min, j_min - 1};
  // To columns, a column of margin on either side; clamped before converting.
  const double first = std::floor((lo + eye_y_) / voxel_size_m_ - 0.5) - 1.0;
  const double last = std::ceil((hi + eye_y_) / voxel_size_m_ - 0.5) + 1.0;
  const int j_first =
      first > j_min ? static_cast<int>(std::min<double>(first, j_max + 1.0)) : j_min;
  const int j_last = last < j_max ? static_cast<int>(std::max<double>(last, j_min - 1.0)) : j_max;
  return {j_first, j_last};
}

std::uint64_t countVoxelsInFrustum(const Frustum& frustum, const FrustumBounds& b) {
  std::uint64_t count = 0;
  forEachColumnInFrustum(frustum, b, [&](int, int, int k0, int k1) {
    count += static_cast<std::uint64_t>(static_cast<std::int64_t>(k1) - k0 + 1);
  });
  return count;
}

std::vector<VoxelIndex> voxelsInFrustum(const Frustum& frustum, const FrustumBounds& b) {
  std::vector<VoxelIndex> out;
  forEachVoxelInFrustum(frustum, b, [&](int i, int j, int k) { out.emplace_back(i, j, k); });
  return out;
}

}  // namespace voxmatch::mining
