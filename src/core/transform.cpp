#include "voxmatch/core/transform.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace voxmatch {

std::optional<Eigen::Quaterniond> quaternionFromXyzw(double x, double y, double z, double w) {
  const Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    return std::nullopt;
  }
  return q.normalized();
}

Eigen::Isometry3d makeRigid(const Eigen::Quaterniond& rotation,
                            const Eigen::Vector3d& translation) {
  Eigen::Isometry3d a_from_b = Eigen::Isometry3d::Identity();
  a_from_b.linear() = rotation.normalized().toRotationMatrix();
  a_from_b.translation() = translation;
  return a_from_b;
}

Eigen::Isometry3d interpolateRigid(const Eigen::Isometry3d& a_from_b0,
                                   const Eigen::Isometry3d& a_from_b1, double alpha) {
  const Eigen::Quaterniond q0(a_from_b0.rotation());
  const Eigen::Quaterniond q1(a_from_b1.rotation());
  const Eigen::Vector3d t =
      (1.0 - alpha) * a_from_b0.translation() + alpha * a_from_b1.translation();
  return makeRigid(q0.slerp(alpha, q1), t);
}

double headingOf(const Eigen::Isometry3d& pose) {
  return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

double rotationAngleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Quaterniond qa(a.rotation());
  const Eigen::Quaterniond qb(b.rotation());
  return qa.angularDistance(qb);
}

Eigen::Isometry3d rigidFromMatrix3x4(const Eigen::Matrix<double, 3, 4>& rt) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rt.leftCols<3>(),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  if (rotation.determinant() < 0.0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1.0;
    rotation = u * svd.matrixV().transpose();
  }
  Eigen::Isometry3d a_from_b = Eigen::Isometry3d::Identity();
  a_from_b.linear() = rotation;
  a_from_b.translation() = rt.col(3);
  return a_from_b;
}

}  // namespace voxmatch
