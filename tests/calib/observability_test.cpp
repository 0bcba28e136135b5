#include "../../src/calib/observability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

namespace voxmatch::calib::detail {
namespace {

// A dense Jacobian in Ceres' CRS form (every entry stored).
ceres::CRSMatrix toCrs(const Eigen::MatrixXd& j) {
  ceres::CRSMatrix crs;
  crs.num_rows = static_cast<int>(j.rows());
  crs.num_cols = static_cast<int>(j.cols());
  crs.rows.push_back(0);
  for (Eigen::Index r = 0; r < j.rows(); ++r) {
    for (Eigen::Index c = 0; c < j.cols(); ++c) {
      crs.cols.push_back(static_cast<int>(c));
      crs.values.push_back(j(r, c));
    }
    crs.rows.push_back(static_cast<int>(crs.cols.size()));
  }
  return crs;
}

// The Schur complement of JᵀJ onto its first six columns, computed directly.
Eigen::Matrix<double, 6, 6> schur(const Eigen::MatrixXd& j) {
  const Eigen::MatrixXd h = j.transpose() * j;
  const Eigen::Index n = h.cols() - 6;
  return h.topLeftCorner(6, 6) -
         h.topRightCorner(6, n) * h.bottomRightCorner(n, n).inverse() * h.bottomLeftCorner(n, 6);
}

TEST(Observability, ReducedInformationIsTheSchurComplementOfTheLandmarksAndKnots) {
  std::srand(7);
  // Two episodes of one knot each (3 columns), two landmarks of 3 parameters, one per episode.
  // Rows touch the extrinsic, their landmark and their episode's knot only.
  const int rows = 40;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(rows, 6 + 6 + 6);
  for (int r = 0; r < rows; ++r) {
    const int episode = r % 2;
    j.block(r, 0, 1, 6) = Eigen::RowVectorXd::Random(6);
    j.block(r, 6 + 3 * episode, 1, 3) = Eigen::RowVectorXd::Random(3);
    j.block(r, 12 + 3 * episode, 1, 3) = Eigen::RowVectorXd::Random(3);
  }
  InformationLayout layout;
  layout.episode_first_knot = {0, 1};
  layout.knot_columns = {0, 1};
  layout.landmark_episode = {0, 1};
  layout.landmark_size = 3;
  const Eigen::Matrix<double, 6, 6> reduced = reducedInformation(toCrs(j), layout);
  EXPECT_TRUE(reduced.isApprox(schur(j), 1e-9)) << reduced << "\n\n" << schur(j);
  // Without drift: only the landmarks are eliminated.
  const Eigen::MatrixXd no_knots =
      (Eigen::MatrixXd(rows, 12) << j.leftCols(6), j.rightCols(6)).finished();
  InformationLayout plain;
  plain.landmark_episode = {0, 0};
  plain.landmark_size = 3;
  EXPECT_TRUE(reducedInformation(toCrs(no_knots), plain).isApprox(schur(no_knots), 1e-9));
}

TEST(Observability, HoldsTheAxesWhoseSigmaExceedsItsLimitWorstFirst) {
  const double r = M_PI / 180.0;  // 1° in radians
  const double m = 0.05;
  // σ = 1 / sqrt(information) on a diagonal: roll 0.5°, pitch 0.5°, yaw 2°, x 1 cm, y 10 cm,
  // z 1 cm.
  Eigen::Matrix<double, 6, 1> sigma;
  sigma << 0.5 * r, 0.5 * r, 2 * r, 0.01, 0.10, 0.01;
  const Eigen::Matrix<double, 6, 6> information =
      sigma.cwiseInverse().cwiseAbs2().asDiagonal().toDenseMatrix();
  const std::array<bool, 6> held = unobservableAxes(information, r, m);
  EXPECT_EQ(held, (std::array<bool, 6>{false, false, true, false, true, false}));
  // An axis the data does not constrain at all is held.
  Eigen::Matrix<double, 6, 6> blind = Eigen::Matrix<double, 6, 6>::Identity() * 1e8;
  blind(3, 3) = 0.0;
  EXPECT_EQ(unobservableAxes(blind, r, m),
            (std::array<bool, 6>{false, false, false, true, false, false}));
  // Two axes that only their sum constrains: one of them is held, then the other is free.
  Eigen::Matrix<double, 6, 6> coupled = Eigen::Matrix<double, 6, 6>::Identity() * 1e8;
  coupled.block<2, 2>(3, 3) << 1e8, 1e8, 1e8, 1e8;
  const std::array<bool, 6> one = unobservableAxes(coupled, r, m);
  EXPECT_EQ(one[3] + one[4], 1);
}

}  // namespace
}  // namespace voxmatch::calib::detail
