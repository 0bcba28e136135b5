#include "observability.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace voxmatch::calib::detail {

Eigen::Matrix<double, 6, 6> reducedInformation(const ceres::CRSMatrix& crs,
                                               const InformationLayout& layout) {
  const std::vector<std::size_t>& knot_columns = layout.knot_columns;
  const int landmark_size = layout.landmark_size;
  const std::size_t episodes = std::max<std::size_t>(1, layout.episode_first_knot.size());
  // Column → (kind, owner, local index).
  enum Kind { kExtrinsic, kKnot, kLandmark };
  struct Column {
    Kind kind;
    std::size_t owner;  // episode (knot) or landmark
    int local;          // within the episode's knot columns, or the landmark's
  };
  std::vector<Column> columns;
  for (int i = 0; i < 6; ++i) columns.push_back({kExtrinsic, 0, i});
  std::vector<int> knots_of_episode(episodes, 0);
  for (const std::size_t knot : knot_columns) {
    std::size_t episode = 0;
    while (episode + 1 < layout.episode_first_knot.size() &&
           layout.episode_first_knot[episode + 1] <= knot) {
      ++episode;
    }
    for (int c = 0; c < 3; ++c) columns.push_back({kKnot, episode, knots_of_episode[episode]++});
  }
  const std::size_t n = layout.landmark_episode.size();
  for (std::size_t l = 0; l < n; ++l) {
    for (int c = 0; c < landmark_size; ++c) columns.push_back({kLandmark, l, c});
  }
  Eigen::Matrix<double, 6, 6> hee = Eigen::Matrix<double, 6, 6>::Zero();
  std::vector<Eigen::MatrixXd> hek(episodes), hkk(episodes);
  for (std::size_t e = 0; e < episodes; ++e) {
    hek[e] = Eigen::MatrixXd::Zero(6, knots_of_episode[e]);
    hkk[e] = Eigen::MatrixXd::Zero(knots_of_episode[e], knots_of_episode[e]);
  }
  std::vector<Eigen::MatrixXd> hel(n), hkl(n), hll(n);
  const auto episode_of = [&](std::size_t landmark) { return layout.landmark_episode[landmark]; };
  for (std::size_t l = 0; l < n; ++l) {
    hel[l] = Eigen::MatrixXd::Zero(6, landmark_size);
    hkl[l] = Eigen::MatrixXd::Zero(knots_of_episode[episode_of(l)], landmark_size);
    hll[l] = Eigen::MatrixXd::Zero(landmark_size, landmark_size);
  }
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int a = crs.rows[r]; a < crs.rows[r + 1]; ++a) {
      const Column& ca = columns[static_cast<std::size_t>(crs.cols[a])];
      for (int b = crs.rows[r]; b < crs.rows[r + 1]; ++b) {
        const Column& cb = columns[static_cast<std::size_t>(crs.cols[b])];
        const double v = crs.values[a] * crs.values[b];
        if (ca.kind == kExtrinsic && cb.kind == kExtrinsic) {
          hee(ca.local, cb.local) += v;
        } else if (ca.kind == kExtrinsic && cb.kind == kKnot) {
          hek[cb.owner](ca.local, cb.local) += v;
        } else if (ca.kind == kKnot && cb.kind == kKnot) {
          hkk[ca.owner](ca.local, cb.local) += v;
        } else if (ca.kind == kExtrinsic && cb.kind == kLandmark) {
          hel[cb.owner](ca.local, cb.local) += v;
        } else if (ca.kind == kKnot && cb.kind == kLandmark) {
          hkl[cb.owner](ca.local, cb.local) += v;
        } else if (ca.kind == kLandmark && cb.kind == kLandmark) {
          hll[ca.owner](ca.local, cb.local) += v;
        }
      }
    }
  }
  for (std::size_t l = 0; l < n; ++l) {
    const Eigen::MatrixXd inverse = hll[l].completeOrthogonalDecomposition().pseudoInverse();
    const std::size_t e = episode_of(l);
    hee -= hel[l] * inverse * hel[l].transpose();
    hek[e] -= hel[l] * inverse * hkl[l].transpose();
    hkk[e] -= hkl[l] * inverse * hkl[l].transpose();
  }
  for (std::size_t e = 0; e < episodes; ++e) {
    if (hkk[e].rows() == 0) continue;
    hee -= hek[e] * hkk[e].completeOrthogonalDecomposition().pseudoInverse() * hek[e].transpose();
  }
  return hee;
}

std::array<bool, 6> unobservableAxes(const Eigen::Matrix<double, 6, 6>& information,
                                     double max_sigma_rad, double max_sigma_m) {
  std::array<bool, 6> held{};
  Eigen::Matrix<double, 6, 1> limit;
  limit << max_sigma_rad, max_sigma_rad, max_sigma_rad, max_sigma_m, max_sigma_m, max_sigma_m;
  // In units of the limits: σ_i ≤ 1 is observable.
  const Eigen::Matrix<double, 6, 6> scaled = limit.asDiagonal() * information * limit.asDiagonal();
  for (int round = 0; round < 6; ++round) {
    std::vector<int> free;
    for (int i = 0; i < 6; ++i) {
      if (!held[i]) free.push_back(i);
    }
    if (free.empty()) break;
    const auto k = static_cast<Eigen::Index>(free.size());
    Eigen::MatrixXd sub(k, k);
    for (Eigen::Index a = 0; a < k; ++a) {
      for (Eigen::Index b = 0; b < k; ++b) sub(a, b) = scaled(free[a], free[b]);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(sub);
    const double largest = std::max(eigen.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
    Eigen::VectorXd inverse_values(k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double v = eigen.eigenvalues()(i);
      inverse_values(i) = v > 1e-12 * largest ? 1.0 / v : 1e24;
    }
    const Eigen::MatrixXd cov =
        eigen.eigenvectors() * inverse_values.asDiagonal() * eigen.eigenvectors().transpose();
    int worst = -1;
    double worst_sigma = 1.0;
    for (Eigen::Index i = 0; i < k; ++i) {
      const double sigma = std::sqrt(std::max(0.0, cov(i, i)));
      if (sigma > worst_sigma) {
        worst_sigma = sigma;
        worst = free[i];
      }
    }
    if (worst < 0) break;
    held[worst] = true;
  }
  return held;
}

}  // namespace voxmatch::calib::detail
