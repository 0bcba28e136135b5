#include "voxmatch/mining/frustum.hpp"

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
  for (std::size_t i = 0; i < 4; ++i) {
    Eigen::Vector3d n = rays[i].cross(rays[(i + 1) % 4]);
    if (n.dot(centre) < 0.0) n = -n;
    f.normals[i] = n;
  }
  return f;
}

bool insideBounded(const Frustum& frustum, const FrustumBounds& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - frustum.eye;
  const double horizontal2 = d.x() * d.x() + d.y() * d.y();
  if (horizontal2 < b.near_m * b.near_m || horizontal2 > b.max_depth_m * b.max_depth_m)
    return false;
  if (b.floor_slab && (p.z() < b.floor_z_m || p.z() > b.floor_z_m + b.slab_height_m)) return false;
  for (const Eigen::Vector3d& n : frustum.normals) {
    if (n.dot(d) < 0.0) return false;
  }
  return true;
}

std::vector<VoxelIndex> voxelsInFrustum(const Frustum& frustum, const FrustumBounds& b) {
  std::vector<VoxelIndex> out;
  forEachVoxelInFrustum(frustum, b, [&](int i, int j, int k) { out.emplace_back(i, j, k); });
  return out;
}

}  // namespace voxmatch::mining
