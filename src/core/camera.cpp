#include "voxmatch/core/camera.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace voxmatch {
namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

}  // namespace

std::string_view toString(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kPlumbBob:
      return "plumb_bob";
  }
  return "none";
}

std::optional<DistortionModel> parseDistortionModel(std::string_view text) {
  if (text == "none" || text.empty()) return DistortionModel::kNone;
  if (text == "plumb_bob" || text == "radtan" || text == "radial-tangential") {
    return DistortionModel::kPlumbBob;
  }
  return std::nullopt;
}

void Camera::validate() const {
  require(width_px > 0 && height_px > 0, "image size must be positive (" +
                                             std::to_string(width_px) + "x" +
                                             std::to_string(height_px) + ")");
  require(K.allFinite(), "camera_matrix has a non-finite entry");
  require(K(0, 1) == 0.0 && K(1, 0) == 0.0 && K(2, 0) == 0.0 && K(2, 1) == 0.0 && K(2, 2) == 1.0,
          "camera_matrix is not of the form [fx 0 cx; 0 fy cy; 0 0 1] (skew is not supported)");
  require(K(0, 0) > 0.0 && K(1, 1) > 0.0, "camera_matrix focal lengths must be positive (fx " +
                                              std::to_string(K(0, 0)) + ", fy " +
                                              std::to_string(K(1, 1)) + ")");
  require(K(0, 2) >= 0.0 && K(0, 2) <= width_px && K(1, 2) >= 0.0 && K(1, 2) <= height_px,
          "camera_matrix principal point lies outside the image (cx " + std::to_string(K(0, 2)) +
              ", cy " + std::to_string(K(1, 2)) + ")");
  for (const double d : distortion) require(std::isfinite(d), "distortion coefficient not finite");
  if (distortion_model == DistortionModel::kNone) {
    for (const double d : distortion) {
      require(d == 0.0, "distortion_model none with non-zero distortion coefficients");
    }
  }
  require(body_from_camera.matrix().allFinite(), "body_from_camera is not finite");
  const Eigen::Matrix3d r = body_from_camera.linear();
  require((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 && r.determinant() > 0,
          "body_from_camera rotation is not a rotation");
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p_in_camera) const {
  if (!(p_in_camera.z() > 0.0)) return std::nullopt;
  return projectIntrinsics(intrinsics(), p_in_camera);
}

std::vector<std::optional<Eigen::Vector2d>> Camera::project(
    const std::vector<Eigen::Vector3d>& p_in_camera) const {
  std::vector<std::optional<Eigen::Vector2d>> pixels(p_in_camera.size());
  for (std::size_t i = 0; i < p_in_camera.size(); ++i) pixels[i] = project(p_in_camera[i]);
  return pixels;
}

Eigen::Vector2d Camera::undistort(const Eigen::Vector2d& pixel) const {
  if (!hasDistortion()) return pixel;
  // cv::undistortPoints' fixed-point iteration for the 5-coefficient model with the criteria
  // COUNT | EPS, 100 steps, 1e-14 px of reprojection error, rounding for rounding (OpenCV's
  // terms in the coefficients this model does not have are zeros added, which move no
  // value): iterated to convergence rather than OpenCV's default five steps, so that
  // project(unproject(p)) returns p to well below a thousandth of a pixel. It also stops once
  // a step returns the iterate itself: a step depends on the iterate alone, so every later
  // step would return it too.
  constexpr int kMaxSteps = 100;
  constexpr double kEpsilonPx = 1e-14;
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3];
  const double k3 = distortion[4];
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  const double u = pixel.x(), v = pixel.y();
  const double x0 = (u - cx) * (1.0 / fx), y0 = (v - cy) * (1.0 / fy);
  double x = x0, y = y0;
  double error = std::numeric_limits<double>::max();
  for (int step = 0; step < kMaxSteps && !(error < kEpsilonPx); ++step) {
    double r2 = x * x + y * y;
    const double icdist = 1 / (1 + ((k3 * r2 + k2) * r2 + k1) * r2);
    if (icdist < 0) {  // the model folds over here (OpenCV's guard): the pinhole estimate
      x = x0;
      y = y0;
      break;
    }
    const double delta_x = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double delta_y = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    const double next_x = (x0 - delta_x) * icdist;
    const double next_y = (y0 - delta_y) * icdist;
    // The new iterate's reprojection error, as OpenCV computes it.
    r2 = next_x * next_x + next_y * next_y;
    const double r4 = r2 * r2;
    const double cdist = 1 + k1 * r2 + k2 * r4 + k3 * (r4 * r2);
    const double xd = next_x * cdist + p1 * (2 * next_x * next_y) + p2 * (r2 + 2 * next_x * next_x);
    const double yd = next_y * cdist + p1 * (r2 + 2 * next_y * next_y) + p2 * (2 * next_x * next_y);
    error = std::sqrt(std::pow(xd * fx + cx - u, 2) + std::pow(yd * fy + cy - v, 2));
    const bool fixed_point = next_x == x && next_y == y;
    x = next_x;
    y = next_y;
    if (fixed_point) break;
  }
  return {fx * x + cx, fy * y + cy};
}

std::vector<Eigen::Vector2d> Camera::undistort(const std::vector<Eigen::Vector2d>& pixels) const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(pixels.size());
  for (const Eigen::Vector2d& p : pixels) out.push_back(undistort(p));
  return out;
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d u = undistort(pixel);
  const Eigen::Vector3d ray = K.inverse() * Eigen::Vector3d(u.x(), u.y(), 1.0);
  return ray.normalized();
}

}  // namespace voxmatch
