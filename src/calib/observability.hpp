#pragma once
// Observability of the extrinsic (private to calib): the information of its six axes with the
// landmarks and drift knots eliminated, and which axes the data cannot determine.

#include <ceres/crs_matrix.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

namespace voxmatch::calib::detail {

/// The columns of a Jacobian in CRS form: the extrinsic's 6 (tangent units: half-angle
/// rotation about the body axes, metres), then the free drift knots' (3 each, in
/// `knot_columns` order, a knot's index being global over the episodes), then the landmarks'
/// (landmark_size each).
struct InformationLayout {
  std::vector<std::size_t> episode_first_knot;  ///< each episode's first knot (empty: no drift)
  std::vector<std::size_t> knot_columns;        ///< the free knots, in column order
  std::vector<std::size_t> landmark_episode;    ///< each landmark's episode (0 without drift)
  int landmark_size = 0;
};

/// The reduced information of the six extrinsic axes: the Gauss–Newton information JᵀJ with
/// every landmark and knot eliminated (Schur complement). Landmarks are eliminated one by one,
/// then each episode's knots together (they couple only through the extrinsic once its
/// landmarks are gone); singular blocks through their pseudo-inverse.
[[nodiscard]] Eigen::Matrix<double, 6, 6> reducedInformation(const ceres::CRSMatrix& crs,
                                                             const InformationLayout& layout);

/// The axes to hold: greedily the axis whose marginal σ (from the inverse of `information`,
/// each axis scaled by its limit: max_sigma_rad for the rotations, max_sigma_m for the
/// translations) is worst, until every remaining one is within its limit. An axis the
/// information does not constrain at all has an infinite σ.
[[nodiscard]] std::array<bool, 6> unobservableAxes(const Eigen::Matrix<double, 6, 6>& information,
                                                   double max_sigma_rad, double max_sigma_m);

}  // namespace voxmatch::calib::detail
