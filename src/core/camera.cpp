#include "voxmatch/core/camera.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <stdexcept>

namespace voxmatch {
namespace {

cv::Matx33d toCv(const Eigen::Matrix3d& k) {
  cv::Matx33d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = k(r, c);
  }
  return m;
}

cv::Mat distortionCoefficients(const Camera& camera) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = camera.distortion[static_cast<std::size_t>(i)];
  return d;
}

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
  return undistort(std::vector<Eigen::Vector2d>{pixel}).front();
}

std::vector<Eigen::Vector2d> Camera::undistort(const std::vector<Eigen::Vector2d>& pixels) const {
  if (!hasDistortion() || pixels.empty()) return pixels;
  std::vector<cv::Point2d> src;
  src.reserve(pixels.size());
  for (const auto& p : pixels) src.emplace_back(p.x(), p.y());
  std::vector<cv::Point2d> dst;
  // Iterate to convergence rather than OpenCV's default five fixed-point steps, so that
  // project(unproject(p)) returns p to well below a thousandth of a pixel.
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14);
  cv::undistortPoints(src, dst, toCv(K), distortionCoefficients(*this), cv::noArray(), toCv(K),
                      criteria);
  std::vector<Eigen::Vector2d> out;
  out.reserve(dst.size());
  for (const auto& p : dst) out.emplace_back(p.x, p.y);
  return out;
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d u = undistort(pixel);
  const Eigen::Vector3d ray = K.inverse() * Eigen::Vector3d(u.x(), u.y(), 1.0);
  return ray.normalized();
}

}  // namespace voxmatch
