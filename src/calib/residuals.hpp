#pragma once
// Cost functions of the extrinsic refinement (private to the library; the tests check their
// derivatives with ceres::GradientChecker).
//
// Parameter blocks, in this order: the rotation of body_from_camera as a quaternion (x y z w,
// Eigen's storage order, on ceres::EigenQuaternionManifold), its translation (m, body frame),
// and the landmark (LandmarkVector); with the drift model, two trajectory knots' corrections
// [dx, dy, θ] follow. The logged robot poses (world_from_body) are constants. The landmark
// fits, which hold the extrinsic and the drift, use LandmarkOnly costs: the landmark alone.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/jet.h>

#include <Eigen/Geometry>
#include <array>

#include "voxmatch/core/camera.hpp"

namespace voxmatch::calib {

/// A landmark: its centre (x, y, z; m, world frame, z at half the object's height), then its
/// footprint: half extents a, b (m) along its own axes and their heading ψ (rad) about the
/// vertical for the cuboid model (CuboidBoxResidual), the footprint radius r in entry 3 for
/// the cylinder model (entries 4 and 5 unused), none for the centre residual.
using LandmarkVector = Eigen::Matrix<double, 6, 1>;

/// The constant parts of one observation: the robot pose of its frame, the intrinsics, the
/// observed pixel and its σ.
struct ObservationModel {
  Eigen::Matrix3d body_from_world_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d world_from_body_translation = Eigen::Vector3d::Zero();
  Intrinsics intrinsics;
  Eigen::Vector2d observed_px = Eigen::Vector2d::Zero();
  double sigma_px = 1.0;
};

[[nodiscard]] ObservationModel makeObservationModel(const Camera& camera,
                                                    const Eigen::Isometry3d& world_from_body,
                                                    const Eigen::Vector2d& observed_px,
                                                    double sigma_px);

/// A robot pose as the residuals see it: the logged body_from_world rotation (a constant),
/// turned by θ about the world's vertical (the drift correction; none for the logged pose),
/// and the body position.
template <typename T>
struct BodyPose {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  Eigen::Matrix3d logged_body_from_world = Eigen::Matrix3d::Identity();
  bool turned = false;  ///< false: θ = 0
  T cos_theta = T(1), sin_theta = T(0);
  Vec3 position = Vec3::Zero();

  /// A world point in the body frame: body_from_world · (p − position).
  Vec3 toBody(const Vec3& p_world) const {
    const Vec3 d = p_world - position;
    if (!turned) return logged_body_from_world * d;
    // Rz(θ)ᵀ first, then the logged rotation.
    const Vec3 unturned(cos_theta * d.x() + sin_theta * d.y(),
                        -sin_theta * d.x() + cos_theta * d.y(), d.z());
    return logged_body_from_world * unturned;
  }
  /// A body-frame point in the world: world_from_body · v.
  Vec3 toWorld(const Vec3& v_body) const {
    const Vec3 w = logged_body_from_world.transpose() * v_body;
    if (!turned) return w + position;
    return Vec3(cos_theta * w.x() - sin_theta * w.y(), sin_theta * w.x() + cos_theta * w.y(),
                w.z()) +
           position;
  }
  /// The rotation body_from_world (tests).
  Eigen::Matrix<T, 3, 3> bodyFromWorld() const {
    Eigen::Matrix<T, 3, 3> rz;
    rz << cos_theta, -sin_theta, T(0), sin_theta, cos_theta, T(0), T(0), T(0), T(1);
    return logged_body_from_world.cast<T>() * rz.transpose();
  }
};

/// The logged pose of the model's frame, as a constant.
template <typename T>
BodyPose<T> loggedPose(const ObservationModel& m) {
  BodyPose<T> pose;
  pose.logged_body_from_world = m.body_from_world_rotation;
  pose.position = m.world_from_body_translation.cast<T>();
  return pose;
}

/// Where a frame lies between two trajectory knots (drift model). A knot's correction is
/// [dx, dy, θ]: the logged poses near the knot map to corrected ones by a rotation θ about
/// the vertical through the knot's anchor (the logged body position at the knot) followed by
/// a horizontal shift (dx, dy) — a rigid motion of the world, so a correction shared by every
/// knot moves the landmarks with it and changes nothing. Between knots, θ, the shift and the
/// anchor are interpolated linearly (alpha 0 at knot a, 1 at knot b).
struct DriftInterpolation {
  double alpha = 0.0;
  Eigen::Vector2d anchor_a = Eigen::Vector2d::Zero();
  Eigen::Vector2d anchor_b = Eigen::Vector2d::Zero();
};

/// Applies the correction interpolated between two knots to the logged pose: world_from_body
/// becomes C ∘ world_from_body.
template <typename T>
BodyPose<T> correctedPose(const ObservationModel& m, const DriftInterpolation& d, const T* knot_a,
                          const T* knot_b) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const T wa = T(1.0 - d.alpha), wb = T(d.alpha);
  const T theta = wa * knot_a[2] + wb * knot_b[2];
  const T shift_x = wa * knot_a[0] + wb * knot_b[0];
  const T shift_y = wa * knot_a[1] + wb * knot_b[1];
  const Eigen::Vector2d anchor = (1.0 - d.alpha) * d.anchor_a + d.alpha * d.anchor_b;
  const T c = cos(theta), s = sin(theta);
  const Vec3 p = m.world_from_body_translation.cast<T>();
  const T rx = p.x() - T(anchor.x()), ry = p.y() - T(anchor.y());
  BodyPose<T> pose;
  pose.logged_body_from_world = m.body_from_world_rotation;
  pose.turned = true;
  pose.cos_theta = c;
  pose.sin_theta = s;
  pose.position = Vec3(T(anchor.x()) + c * rx - s * ry + shift_x,
                       T(anchor.y()) + s * rx + c * ry + shift_y, p.z());
  return pose;
}

/// The value of a scalar: itself for double, the value part for a ceres::Jet.
inline double scalarOf(double x) { return x; }
template <typename T, int N>
double scalarOf(const ceres::Jet<T, N>& x) {
  return x.a;
}

/// Projects a camera-frame point with the camera's closed-form model (projectIntrinsics);
/// false when the point is behind the camera (within 1 µm of its plane).
template <typename T>
bool projectCameraPoint(const ObservationModel& m, const Eigen::Matrix<T, 3, 1>& p_camera,
                        T* pixel) {
  if (!(p_camera.z() > T(1e-6))) return false;
  const Eigen::Matrix<T, 2, 1> uv = projectIntrinsics(m.intrinsics, p_camera);
  pixel[0] = uv.x();
  pixel[1] = uv.y();
  return true;
}

/// Projects a world point through the body pose and the candidate extrinsic with the
/// camera's closed-form plumb_bob model; false when the point is behind the camera.
template <typename T>
bool projectWorldPoint(const ObservationModel& m, const BodyPose<T>& pose,
                       const T* q_body_from_camera, const T* t_body_from_camera, const T* p_world,
                       T* pixel) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const Eigen::Map<const Eigen::Quaternion<T>> q(q_body_from_camera);
  const Eigen::Map<const Vec3> t(t_body_from_camera);
  const Eigen::Map<const Vec3> p(p_world);
  const Vec3 p_body = pose.toBody(p);
  const Vec3 p_camera = q.conjugate() * (p_body - t);
  return projectCameraPoint(m, p_camera, pixel);
}

/// camera_from_world through the body pose and the candidate extrinsic, as a rotation matrix
/// and a translation (for residuals that project many points of one frame).
template <typename T>
void cameraFromWorld(const BodyPose<T>& pose, const T* q_body_from_camera,
                     const T* t_body_from_camera, Eigen::Matrix<T, 3, 3>& rotation,
                     Eigen::Matrix<T, 3, 1>& translation) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const Eigen::Map<const Eigen::Quaternion<T>> q(q_body_from_camera);
  const Eigen::Matrix<T, 3, 3> camera_from_body = q.toRotationMatrix().transpose();
  if (pose.turned) {
    rotation = camera_from_body * pose.bodyFromWorld();
  } else {
    rotation = camera_from_body * pose.logged_body_from_world.template cast<T>();
  }
  translation =
      -(rotation * pose.position) - camera_from_body * Eigen::Map<const Vec3>(t_body_from_camera);
}

/// As above, through the logged pose.
template <typename T>
bool projectWorldPoint(const ObservationModel& m, const T* q_body_from_camera,
                       const T* t_body_from_camera, const T* p_world, T* pixel) {
  return projectWorldPoint(m, loggedPose<T>(m), q_body_from_camera, t_body_from_camera, p_world,
                           pixel);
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
bool outlinePointResidual(const ObservationModel& m, const BodyPose<T>& pose, const T* q,
                          const T* t, const T* landmark, double side, const T& z, T* residual) {
  // The camera centre in the world: world_from_body · t.
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const Vec3 eye = pose.toWorld(Vec3(Eigen::Map<const Vec3>(t)));
  const T dx = landmark[0] - eye.x(), dy = landmark[1] - eye.y();
  const T horizontal = sqrt(dx * dx + dy * dy + T(1e-12));
  const T point[3] = {landmark[0] + T(side) * landmark[3] * dx / horizontal,
                      landmark[1] + T(side) * landmark[3] * dy / horizontal, z};
  T pixel[2];
  if (!projectWorldPoint(m, pose, q, t, point, pixel)) return false;
  whiten(m, pixel, residual);
  return true;
}

// Each residual below evaluates on a given pose (`evaluate`) and, as a functor of
// (q, t, landmark), on the logged pose; Drifting<Residual> is the same residual on the pose
// corrected by the drift model, a functor of (q, t, landmark, knot a, knot b).

/// The landmark projects to the box centre: 2 residuals, (projection − centre) / σ.
struct CentreResidual {
  static constexpr int kSize = 2;  ///< residuals
  ObservationModel model;
  template <typename T>
  bool evaluate(const BodyPose<T>& pose, const T* q, const T* t, const T* landmark,
                T* residual) const {
    T pixel[2];
    if (!projectWorldPoint(model, pose, q, t, landmark, pixel)) return false;
    whiten(model, pixel, residual);
    return true;
  }
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    return evaluate(loggedPose<T>(model), q, t, landmark, residual);
  }
};

/// The object rests on the floor: its contact point nearest the camera — the landmark's floor
/// point (x, y, floor_z) moved by the footprint radius r towards the camera, horizontally —
/// projects to the box's bottom centre (the lowest point of the object in the image). 2
/// residuals, whitened like CentreResidual.
struct FloorContactResidual {
  static constexpr int kSize = 2;  ///< residuals
  ObservationModel model;
  double floor_z_m = 0.0;
  template <typename T>
  bool evaluate(const BodyPose<T>& pose, const T* q, const T* t, const T* landmark,
                T* residual) const {
    return outlinePointResidual(model, pose, q, t, landmark, -1.0, T(floor_z_m), residual);
  }
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    return evaluate(loggedPose<T>(model), q, t, landmark, residual);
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
  static constexpr int kSize = 2;  ///< residuals
  ObservationModel model;
  double floor_z_m = 0.0;
  double side = -1.0;
  template <typename T>
  bool evaluate(const BodyPose<T>& pose, const T* q, const T* t, const T* landmark,
                T* residual) const {
    return outlinePointResidual(model, pose, q, t, landmark, side,
                                T(2) * landmark[2] - T(floor_z_m), residual);
  }
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    return evaluate(loggedPose<T>(model), q, t, landmark, residual);
  }
};

/// The object is an upright cuboid resting on the floor: footprint centre (x, y), half
/// extents a, b along its own axes turned ψ about the vertical, from the floor (floor_z) to
/// its top at 2 z − floor_z. Its box spans its silhouette, and the silhouette of a convex
/// body spans the projections of its corners, so the predicted box is the bounding box of
/// the 8 corners' projections (the corner that is extreme changes with the view: the cost is
/// piecewise smooth). This is how a detector boxes a shoe, a box or a parked car: the
/// cylinder model (TopEdgeResidual, FloorContactResidual) reads the box's middle column as
/// the centre's and its bottom as a contact a fixed r nearer, which for a cuboid seen
/// obliquely is off by a share of its size that changes with the view (the yaw it cost:
/// docs/calibration.md). 4 residuals: the box's x_min, x_max, y_min, y_max, each
/// (prediction − observation) / σ; false when a corner is nearer than 5 cm to the camera
/// plane.
struct CuboidBoxResidual {
  static constexpr int kSize = 4;                   ///< residuals
  static constexpr double kMinCornerDepthM = 0.05;  ///< nearer: no prediction
  static constexpr double kTiePx = 1e-6;            ///< corners this near an extreme contend
  ObservationModel model;       ///< pose, intrinsics and σ (observed_px is not read)
  std::array<double, 4> box{};  ///< observed x_min, x_max, y_min, y_max (px)
  double floor_z_m = 0.0;
  template <typename T>
  bool evaluate(const BodyPose<T>& pose, const T* q, const T* t, const T* landmark,
                T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    Eigen::Matrix<T, 3, 3> rotation;
    Vec3 translation;
    cameraFromWorld(pose, q, t, rotation, translation);
    // Corners in the camera frame: the floor point under the centre, ± a along the footprint's
    // first axis (cos ψ, sin ψ, 0), ± b along its second (−sin ψ, cos ψ, 0), + the height.
    const T c = cos(landmark[5]), s = sin(landmark[5]);
    const Vec3 base = rotation * Vec3(landmark[0], landmark[1], T(floor_z_m)) + translation;
    const Vec3 along_a = rotation * Vec3(c * landmark[3], s * landmark[3], T(0));
    const Vec3 along_b = rotation * Vec3(-s * landmark[4], c * landmark[4], T(0));
    const Vec3 up = rotation.col(2) * (T(2) * (landmark[2] - T(floor_z_m)));
    // The corners' values first: which corner is extreme is decided on them, and only the
    // contenders are projected again as T (with Jets, the projection is most of the cost).
    // Contenders are the corners within kTiePx of an extreme, so the choice is the one a
    // projection of all 8 as T makes (the lowest index among exact ties).
    // Corner i of the cuboid from its base point and three edge vectors, in T or in values.
    const auto cornerOf = [](auto c, const auto& a, const auto& b, const auto& up, int i) {
      c += (i & 1) != 0 ? decltype(c)(a) : decltype(c)(-a);
      c += (i & 2) != 0 ? decltype(c)(b) : decltype(c)(-b);
      if ((i & 4) != 0) c += up;
      return c;
    };
    const auto value = [](const Vec3& v) {
      return Eigen::Vector3d(scalarOf(v.x()), scalarOf(v.y()), scalarOf(v.z()));
    };
    const Eigen::Vector3d base_value = value(base), a_value = value(along_a);
    const Eigen::Vector3d b_value = value(along_b), up_value = value(up);
    std::array<Eigen::Vector2d, 8> pixel_value;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d c = cornerOf(base_value, a_value, b_value, up_value, i);
      // A corner this close to the camera plane would put the box off the image (boxes
      // touching the border are left out) and its projection towards infinity.
      if (!(c.z() > kMinCornerDepthM)) return false;
      if (!projectCameraPoint(model, c, pixel_value[i].data())) return false;
    }
    Eigen::Vector2d lo_value = pixel_value[0], hi_value = pixel_value[0];
    for (const Eigen::Vector2d& p : pixel_value) {
      lo_value = lo_value.cwiseMin(p);
      hi_value = hi_value.cwiseMax(p);
    }
    T lo_u(0), hi_u(0), lo_v(0), hi_v(0);
    bool first = true;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector2d& p = pixel_value[i];
      if (!((p.array() <= lo_value.array() + kTiePx).any() ||
            (p.array() >= hi_value.array() - kTiePx).any())) {
        continue;
      }
      T pixel[2];
      if (!projectCameraPoint(model, cornerOf(base, along_a, along_b, up, i), pixel)) {
        return false;
      }
      if (first || pixel[0] < lo_u) lo_u = pixel[0];
      if (first || pixel[0] > hi_u) hi_u = pixel[0];
      if (first || pixel[1] < lo_v) lo_v = pixel[1];
      if (first || pixel[1] > hi_v) hi_v = pixel[1];
      first = false;
    }
    if (first) return false;  // no value compares: NaN
    const T sigma(model.sigma_px);
    residual[0] = (lo_u - T(box[0])) / sigma;
    residual[1] = (hi_u - T(box[1])) / sigma;
    residual[2] = (lo_v - T(box[2])) / sigma;
    residual[3] = (hi_v - T(box[3])) / sigma;
    return true;
  }
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    return evaluate(loggedPose<T>(model), q, t, landmark, residual);
  }
};

/// A robust loss applied to each residual on its own: r ↦ sign(r) √ρ(r²), so that the squared
/// norm of the output is Σᵢ ρ(rᵢ²) — the loss of every box edge by itself (an occluder moves one
/// or two edges of a box; the others still count). ρ is Ceres' CauchyLoss or HuberLoss of
/// `scale` (whitened units); near r = 0 the output is r.
struct EdgeLoss {
  bool huber = false;
  double scale = 2.0;
  template <typename T>
  T operator()(const T& r) const {
    using std::abs;
    using std::log1p;
    using std::sqrt;
    const double c2 = scale * scale;
    if (huber) {
      if (!(abs(r) > T(scale))) return r;
      const T root = sqrt(T(2.0 * scale) * abs(r) - T(c2));
      return r < T(0) ? T(-root) : root;
    }
    // Cauchy: ρ(s) = c² log(1 + s / c²); r √(ρ(r²) / r²), the ratio's series for small r.
    const T x = r * r / T(c2);
    const T ratio = x < T(1e-8) ? T(1.0) - x / T(2.0) : log1p(x) / x;
    return r * sqrt(ratio);
  }
};

/// `Residual` with EdgeLoss applied to each of its outputs (used without a Ceres loss).
template <typename Residual>
struct EdgeWise : Residual {
  EdgeLoss loss;
  template <typename T>
  bool evaluate(const BodyPose<T>& pose, const T* q, const T* t, const T* landmark,
                T* residual) const {
    if (!Residual::evaluate(pose, q, t, landmark, residual)) return false;
    for (int i = 0; i < Residual::kSize; ++i) residual[i] = loss(residual[i]);
    return true;
  }
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, T* residual) const {
    return evaluate(loggedPose<T>(this->model), q, t, landmark, residual);
  }
};

/// A residual on the drift-corrected pose of its frame.
template <typename Residual>
struct Drifting {
  static constexpr int kSize = Residual::kSize;
  Residual residual;
  DriftInterpolation drift;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* landmark, const T* knot_a, const T* knot_b,
                  T* out) const {
    return residual.evaluate(correctedPose(residual.model, drift, knot_a, knot_b), q, t, landmark,
                             out);
  }
};

/// A residual with the extrinsic (and, with the drift model, the frame's two knots) held: a
/// functor of the landmark alone, for the landmark fits. The held values enter as constants,
/// so its values and landmark derivatives are those of the full cost, to the last bit, with 6
/// derivative lanes to carry instead of 13 or 19.
template <typename Residual>
struct LandmarkOnly {
  static constexpr int kSize = Residual::kSize;
  Residual residual;
  std::array<double, 4> q{};  ///< body_from_camera rotation, x y z w
  std::array<double, 3> t{};  ///< body_from_camera translation (m)
  bool drifting = false;      ///< false: the logged pose (the rest is not read)
  DriftInterpolation drift;
  std::array<double, 3> knot_a{}, knot_b{};
  template <typename T>
  bool operator()(const T* landmark, T* out) const {
    const T q_held[4] = {T(q[0]), T(q[1]), T(q[2]), T(q[3])};
    const T t_held[3] = {T(t[0]), T(t[1]), T(t[2])};
    if (!drifting) {
      return residual.evaluate(loggedPose<T>(residual.model), q_held, t_held, landmark, out);
    }
    const T a[3] = {T(knot_a[0]), T(knot_a[1]), T(knot_a[2])};
    const T b[3] = {T(knot_b[0]), T(knot_b[1]), T(knot_b[2])};
    return residual.evaluate(correctedPose(residual.model, drift, a, b), q_held, t_held, landmark,
                             out);
  }
};

/// The drift between two consecutive knots is small: 3 residuals, the change of θ over
/// sigma_rad and the difference of the two corrections at knot b's anchor (where the robot
/// is then) over sigma_m.
struct DriftPrior {
  Eigen::Vector2d anchor_a = Eigen::Vector2d::Zero();
  Eigen::Vector2d anchor_b = Eigen::Vector2d::Zero();
  double sigma_m = 1.0;
  double sigma_rad = 1.0;
  template <typename T>
  bool operator()(const T* knot_a, const T* knot_b, T* residual) const {
    const T c = cos(knot_a[2]), s = sin(knot_a[2]);
    const T rx = T(anchor_b.x() - anchor_a.x()), ry = T(anchor_b.y() - anchor_a.y());
    // C_a(anchor_b) − C_b(anchor_b).
    const T ex = T(anchor_a.x()) + c * rx - s * ry + knot_a[0] - T(anchor_b.x()) - knot_b[0];
    const T ey = T(anchor_a.y()) + s * rx + c * ry + knot_a[1] - T(anchor_b.y()) - knot_b[1];
    residual[0] = ex / T(sigma_m);
    residual[1] = ey / T(sigma_m);
    residual[2] = (knot_b[2] - knot_a[2]) / T(sigma_rad);
    return true;
  }
};

/// A weak prior on a cuboid landmark's footprint: (a − a0, b − b0) / sigma_m and
/// (ψ − ψ0) / sigma_rad. The boxes leave some footprints partly free — a side never seen
/// (an object only ever seen end-on: moving its centre away while its far side grows changes
/// no box), or a footprint shrunk to a point (a thin cable) whose heading is free — and
/// ceres::Covariance cannot invert a Jacobian with a free direction. With σ as large as the
/// largest footprint the prior changes nothing that the boxes determine. 3 residuals on the
/// landmark block.
struct FootprintPrior {
  double a0_m = 0.0, b0_m = 0.0, psi0_rad = 0.0;
  double sigma_m = 1.0, sigma_rad = 1.0;
  template <typename T>
  bool operator()(const T* landmark, T* residual) const {
    residual[0] = (landmark[3] - T(a0_m)) / T(sigma_m);
    residual[1] = (landmark[4] - T(b0_m)) / T(sigma_m);
    residual[2] = (landmark[5] - T(psi0_rad)) / T(sigma_rad);
    return true;
  }
};

[[nodiscard]] inline ceres::CostFunction* makeFootprintPriorCost(const FootprintPrior& prior) {
  return new ceres::AutoDiffCostFunction<FootprintPrior, 3, 6>(new FootprintPrior(prior));
}

/// The cost of a residual on the logged pose: parameter blocks q, t, landmark (6).
template <typename Residual>
[[nodiscard]] ceres::CostFunction* makeCost(const Residual& residual) {
  return new ceres::AutoDiffCostFunction<Residual, Residual::kSize, 4, 3, 6>(
      new Residual(residual));
}

/// The cost of a residual on the drift-corrected pose: q, t, landmark, knot a, knot b.
template <typename Residual>
[[nodiscard]] ceres::CostFunction* makeDriftingCost(const Residual& residual,
                                                    const DriftInterpolation& drift) {
  return new ceres::AutoDiffCostFunction<Drifting<Residual>, Residual::kSize, 4, 3, 6, 3, 3>(
      new Drifting<Residual>{residual, drift});
}

/// The cost of a residual with the extrinsic and the knots held: the landmark (6) alone.
template <typename Residual>
[[nodiscard]] ceres::CostFunction* makeLandmarkCost(const LandmarkOnly<Residual>& residual) {
  return new ceres::AutoDiffCostFunction<LandmarkOnly<Residual>, Residual::kSize, 6>(
      new LandmarkOnly<Residual>(residual));
}

[[nodiscard]] inline ceres::CostFunction* makeDriftPriorCost(const DriftPrior& prior) {
  return new ceres::AutoDiffCostFunction<DriftPrior, 3, 3, 3>(new DriftPrior(prior));
}

}  // namespace voxmatch::calib
