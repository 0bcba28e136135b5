#include "voxmatch/mining/frustum.hpp"

#include <utility>

namespace voxmatch::mining {

Frustum makeFrustum(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                    const Box& box_px) {
  const std::vector<Eigen::Vector2d> corners =
      camera.undistort(std::vector<Eigen::Vector2d>{{box_px.x_min, box_px.y_min},
                                                    {box_px.x_max, box_px.y_min},
                                                    {box_px.x_max, box_px.y_max},
                                                    {box_px.x_min, box_px.y_max}});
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

void boundByFloorContact(Frustum& frustum, double floor_z_m, double object_depth_m,
                         std::optional<double> near_margin_m) {
  const Eigen::Vector3d& eye = frustum.eye;
  std::array<Eigen::Vector2d, 2> contact;
  for (std::size_t c = 0; c < 2; ++c) {
    const Eigen::Vector3d& ray = frustum.rays[2 + c];
    // The ray must descend, and meet the floor below the eye.
    if (!(ray.z() < 0.0) || !(eye.z() > floor_z_m)) return;
    const double t = (floor_z_m - eye.z()) / ray.z();
    contact[c] = (eye + t * ray).head<2>();
  }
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
  const Eigen::Vector3d& eye = frustum.eye;
  if (!(eye.z() > floor_z_m)) return std::nullopt;
  // rays: top-left, top-right, bottom-right, bottom-left; each top corner above its bottom one.
  constexpr std::array<std::pair<std::size_t, std::size_t>, 2> kSides = {{{0, 3}, {1, 2}}};
  double sum = 0.0;
  for (const auto& [top, bottom] : kSides) {
    const Eigen::Vector3d& down = frustum.rays[bottom];
    const Eigen::Vector3d& up = frustum.rays[top];
    if (!(down.z() < 0.0)) return std::nullopt;
    const double distance = (floor_z_m - eye.z()) / down.z() * down.head<2>().norm();
    const double horizontal = up.head<2>().norm();
    if (!(horizontal > 1e-12)) return std::nullopt;
    sum += eye.z() + up.z() * distance / horizontal - floor_z_m;
  }
  return sum / 2.0;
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
