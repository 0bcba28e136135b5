#pragma once
// Pinhole camera with optional radial-tangential distortion, and its mounting extrinsic.
//
// Camera frame: x right, y down, z forward (optical axis), as in OpenCV and ROS. Pixel
// coordinates are those of K (OpenCV, ROS, KITTI, COCO boxes): x to the right, y down, in
// pixels; the image area is taken as [0, width] × [0, height].
//
// Distortion follows ROS camera_info's `plumb_bob` model (OpenCV's 5-coefficient model,
// coefficients k1 k2 p1 p2 k3); `none` means an ideal pinhole. Undistortion is OpenCV's
// fixed-point iteration (cv::undistortPoints iterated to convergence), evaluated here with the
// same arithmetic, and projection the same closed-form model evaluated directly (both are
// checked against OpenCV in the tests: undistortion bit for bit, projection to 1e-9 px),
// since they run for every box and sample point in the simulator and the miners, and
// OpenCV's per-call overhead is many times the arithmetic.

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace voxmatch {

enum class DistortionModel { kNone, kPlumbBob };

/// What projection needs of a camera: focal lengths, principal point (pixels) and, when
/// `distorted`, the plumb_bob coefficients k1 k2 p1 p2 k3.
struct Intrinsics {
  double fx = 1.0, fy = 1.0, cx = 0.0, cy = 0.0;
  bool distorted = false;
  std::array<double, 5> k{};
};

/// The closed-form projection (pinhole, then plumb_bob distortion when `in.distorted`) of a
/// camera-frame point with z ≠ 0, for any scalar type T: doubles for Camera::project, Ceres
/// Jets for the calibration's residuals — one model for both. The caller decides which
/// depths count as in front.
template <typename T>
[[nodiscard]] Eigen::Matrix<T, 2, 1> projectIntrinsics(const Intrinsics& in,
                                                       const Eigen::Matrix<T, 3, 1>& p_in_camera) {
  const T x = p_in_camera.x() / p_in_camera.z();
  const T y = p_in_camera.y() / p_in_camera.z();
  T xd = x, yd = y;
  if (in.distorted) {
    // Brown–Conrady radial-tangential model, as OpenCV and ROS plumb_bob define it.
    const auto& [k1, k2, p1, p2, k3] = in.k;
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + r2 * (T(k1) + r2 * (T(k2) + r2 * T(k3)));
    xd = x * radial + T(2.0 * p1) * x * y + T(p2) * (r2 + T(2.0) * x * x);
    yd = y * radial + T(p1) * (r2 + T(2.0) * y * y) + T(2.0 * p2) * x * y;
  }
  return {T(in.fx) * xd + T(in.cx), T(in.fy) * yd + T(in.cy)};
}

/// "none" or "plumb_bob" (ROS spelling; "radtan" is accepted as an alias when parsing).
[[nodiscard]] std::string_view toString(DistortionModel model);
[[nodiscard]] std::optional<DistortionModel> parseDistortionModel(std::string_view text);

struct Camera {
  int width_px = 0;
  int height_px = 0;
  /// Intrinsic matrix [fx 0 cx; 0 fy cy; 0 0 1], pixels (no skew, as in OpenCV's model).
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  DistortionModel distortion_model = DistortionModel::kNone;
  /// k1 k2 p1 p2 k3 for kPlumbBob; all zero for kNone.
  std::array<double, 5> distortion{};
  /// The camera's mounting on the robot body: p_in_body = body_from_camera * p_in_camera.
  Eigen::Isometry3d body_from_camera = Eigen::Isometry3d::Identity();

  /// Throws std::invalid_argument naming the field when the camera is unusable: image size
  /// not positive; K not of the form above (zero skew) with finite fx, fy > 0 and the principal
  /// point inside the image; non-finite distortion; non-zero coefficients with model none;
  /// body_from_camera not finite or its rotation not orthonormal.
  void validate() const;

  /// Pixel of a point in the camera frame (distorted when the model says so). std::nullopt
  /// when the point is not in front of the camera (z <= 0). The pixel may lie outside the
  /// image; see contains().
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_in_camera) const;

  /// Batch form of project(): one entry per point, std::nullopt for points behind.
  [[nodiscard]] std::vector<std::optional<Eigen::Vector2d>> project(
      const std::vector<Eigen::Vector3d>& p_in_camera) const;

  /// Unit-length viewing ray (camera frame, z > 0) through a distorted pixel.
  [[nodiscard]] Eigen::Vector3d unproject(const Eigen::Vector2d& pixel) const;

  /// Undistorted pixel: where the ray through `pixel` meets the image of an ideal pinhole
  /// camera with the same K. Identity for model none.
  [[nodiscard]] Eigen::Vector2d undistort(const Eigen::Vector2d& pixel) const;
  [[nodiscard]] std::vector<Eigen::Vector2d> undistort(
      const std::vector<Eigen::Vector2d>& pixels) const;

  /// Whether a pixel lies in the image area [0, width] × [0, height].
  [[nodiscard]] bool contains(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0.0 && pixel.x() <= width_px && pixel.y() >= 0.0 && pixel.y() <= height_px;
  }

  [[nodiscard]] bool hasDistortion() const { return distortion_model != DistortionModel::kNone; }
  /// The intrinsics projectIntrinsics() uses.
  [[nodiscard]] Intrinsics intrinsics() const {
    return {K(0, 0), K(1, 1), K(0, 2), K(1, 2), hasDistortion(), distortion};
  }
};

}  // namespace voxmatch
