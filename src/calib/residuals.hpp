#pragma once
// Cost functions of the extrinsic refinement (private to the library; the tests check their
// derivatives with ceres::GradientChecker).
//
// Parameter blocks, in this order: the rotation of body_from_camera as a quaternion (x y z w,
// Eigen's storage order, on ceres::EigenQuaternionManifold), its translation (m, body frame),
// and the landmark: its centre (m, world frame) and its footprint radius r (m). Robot poses
// (world_from_body) are constants.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>

#include <Eigen/Geometry>
#include <array>

#include "voxmatch/core/camera.hpp"

namespace voxmatch::calib {

/// The constant parts of one observation: the robot pose of its frame, the intrinsics, the
/// observed pixel and its σ.
struct ObservationModel {
  Eigen::Matrix3d body_from_world_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d world_from_body_translation = Eigen::Vector3d::Zero();
  double fx = 1, fy = 1, cx = 0, cy = 0;
  bool distorted = false;
  std::array<double, 5> k{};  ///< k1 k2 p1 p2 k3
  Eigen::Vector2d observed_px = Eigen::Vector2d::Zero();
  double sigma_px = 1.0;
};

[[nodiscard]] ObservationModel makeObservationModel(const Camera& camera,
                                                    const Eigen::Isometry3d& world_from_body,
                                                    const Eigen::Vector2d& observed_px,
                                                    double sigma_px);

/// Projects a world point through the body pose and the candidate extrinsic with the
/// camera's closed-form plumb_bob model; false when the point is behind the camera.
template <typename T>
bool projectWorldPoint(const ObservationModel& m, const T* q_body_from_camera,
                       const T* t_body_from_camera, const T* p_world, T* pixel) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const Eigen::Map<const Eigen::Quaternion<T>> q(q_body_from_camera);
  const Eigen::Map<const Vec3> t(t_body_from_camera);
  const Eigen::Map<const Vec3> p(p_world);
  const Vec3 p_body =
      m.body_from_world_rotation.cast<T>() * (p - m.world_from_body_translation.cast<T>());
  const Vec3 p_camera = q.conjugate() * (p_body - t);
  if (!(p_camera.z() > T(1e-6))) return false;
  const T x = p_camera.x() / p_camera.z();
  const T y = p_camera.y() / p_camera.z();
  T xd = x, yd = y;
  if (m.distorted) {
    const T r2 = x * x + y * y;
    const T radial = T(1) + r2 * (T(m.k[0]) + r2 * (T(m.k[1]) + r2 * T(m.k[4])));
    xd = x * radial + T(2 * m.k[2]) * x * y + T(m.k[3]) * (r2 + T(2) * x * x);
    yd = y * radial + T(m.k[2]) * (r2 + T(2) * y * y) + T(2 * m.k[3]) * x * y;
  }
  pixel[0] = T(m.fx) * xd + T(m.cx);
  pixel[1] = T(m.fy) * yd + T(m.cy);
  return true;
}

/// (projection − observed pixel) / σ: the 2 whitened residuals of every cost below.
template <typename T>
void whiten(const ObservationModel& m, const T* pixel, T* residual) {
  residual[0] = (pixel[0] - T(m.observed_px.x())) / T(m.sigma_px);
  residual[1] = (pixel[1] - T(m.observed_px.y())) / T(m.sigma_px);
}

/// A point of the object's outline projects to the model's observed pixel: the landmark's
/// (x, y) moved horizontally by `side` × its footprint radius r along the direction from the
/// camera (−1: towards the camera, +1: away from it), at height z. 2 whitened residuals.
template <typename T>
bool outlinePointResidual(const ObservationModel& m, const T* q, const T* t, const T* landmark,
                          double side, const T& z, T* residual) {
  // The camera centre in the world: world_from_body · t.
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const Vec3 eye =
      m.body_from_world_rotation.transpose().template cast<T>() * Eigen::Map<const Vec3>(t) +
      m.world_from_body_translation.cast<T>();
  const T dx = landmark[0] - eye.x(), dy = landmark[1] - eye.y();
  const T horizontal = sqrt(dx * dx + dy * dy + T(1e-12));
  const T point[3] = {landmark[0] + T(side) * landmark[3] * dx / horizontal,
                      landmark[1] + T(side) * landmark[3] * dy / horizontal, z};
  T pixel[2];
  if (!projectWorldPoint(m, q, t, point, pixel)) return false;
  whiten(m, pixel, residual);
  return true;
}

/// The landmark projects to the box centre: 2 residuals, (projection − centre) / σ.
struct CentreResidual {
  ObservationModel model;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    T pixel[2];
    if (!projectWorldPoint(model, q, t, landmark, pixel)) return false;
    whiten(model, pixel, residual);
    return true;
  }
};

/// The object rests on the floor: its contact point nearest the camera — the landmark's floor
/// point (x, y, floor_z) moved by the footprint radius r towards the camera, horizontally —
/// projects to the box's bottom centre (the lowest point of the object in the image). 2
/// residuals, whitened like CentreResidual.
struct FloorContactResidual {
  ObservationModel model;
  double floor_z_m = 0.0;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    return outlinePointResidual(model, q, t, landmark, -1.0, T(floor_z_m), residual);
  }
};

/// The object's top edge projects to the box's top centre. The landmark centre is at half the
/// object's height, so its top is at 2 z − floor_z; seen from below the top (a floor robot's
/// camera under a taller object) the top edge in view is the near one, the footprint radius r
/// towards the camera (`side` −1), and seen from above it is the far one, r away (`side` +1).
/// The side is fixed per observation when the problem is built (from the initial landmark
/// and the nominal extrinsic), so the cost is smooth; near the switch both edges project
/// close to the horizon, so a wrong side costs little. Without this the box centre would be
/// read as the projection of the object's centre, which it is not for a low camera (the
/// pitch and height it cost: docs/calibration.md). 2 residuals, whitened like CentreResidual.
struct TopEdgeResidual {
  ObservationModel model;
  double floor_z_m = 0.0;
  double side = -1.0;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    return outlinePointResidual(model, q, t, landmark, side, T(2) * landmark[2] - T(floor_z_m),
                                residual);
  }
};

[[nodiscard]] inline ceres::CostFunction* makeCentreCost(const ObservationModel& model) {
  return new ceres::AutoDiffCostFunction<CentreResidual, 2, 4, 3, 4>(new CentreResidual{model});
}

[[nodiscard]] inline ceres::CostFunction* makeTopEdgeCost(const ObservationModel& model,
                                                          double floor_z_m, double side) {
  return new ceres::AutoDiffCostFunction<TopEdgeResidual, 2, 4, 3, 4>(
      new TopEdgeResidual{model, floor_z_m, side});
}

[[nodiscard]] inline ceres::CostFunction* makeFloorContactCost(const ObservationModel& model,
                                                               double floor_z_m) {
  return new ceres::AutoDiffCostFunction<FloorContactResidual, 2, 4, 3, 4>(
      new FloorContactResidual{model, floor_z_m});
}

}  // namespace voxmatch::calib
