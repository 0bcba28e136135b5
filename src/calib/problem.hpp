#pragma once
// The refinement's problem (private to calib): observations of landmarks built from the
// associations, the drift model's knots, and a solution's parameters.

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "residuals.hpp"
#include "voxmatch/calib/extrinsic_refiner.hpp"

namespace voxmatch::calib::detail {

constexpr double kDeg = M_PI / 180.0;
constexpr double kInitialRadiusM = 0.05;  ///< a landmark's footprint to start with

struct Observation {
  std::size_t landmark = 0;
  std::size_t detection = 0;  ///< index in its episode's detections (for the landmark report)
  ObservationModel centre;
  ObservationModel bottom;
  ObservationModel top;         ///< the box's top centre
  std::array<double, 4> box{};  ///< x_min, x_max, y_min, y_max (cuboid model)
  double top_side = -1.0;  ///< −1: the top edge in view is the near one (camera below the top)
  double floor_z_m = 0.0;  ///< the floor under the object, as seen from this frame
  // Drift model: the knots the frame lies between (global indices) and where.
  std::size_t knot_a = 0, knot_b = 0;
  DriftInterpolation drift;
};

// An episode's trajectory knots (drift model): count knots from index `first`, evenly spaced
// in time from t0_s by step_s.
struct EpisodeKnots {
  std::size_t first = 0;
  std::size_t count = 0;
  double t0_s = 0.0;
  double step_s = 1.0;
};

struct KnotPrior {
  std::size_t a = 0, b = 0;
  DriftPrior cost;
};

struct Data {
  // Initial landmarks: centre triangulated with the nominal extrinsic, footprint half extents
  // (or radius) 5 cm, heading 0.
  std::vector<LandmarkVector> landmarks;
  std::vector<std::size_t> landmark_episode;
  std::vector<Observation> observations;
  // Drift model (empty without it): knots of every episode, their anchors, the priors
  // between consecutive knots. Each episode's first knot is held at zero (the gauge).
  std::vector<EpisodeKnots> episode_knots;
  std::vector<Eigen::Vector2d> knot_anchors;
  std::vector<bool> knot_held;
  std::vector<KnotPrior> priors;
};

struct Solution {
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
  std::vector<LandmarkVector> landmarks;
  std::vector<Eigen::Vector3d> knots;  ///< drift corrections [dx, dy, θ]
  int iterations = 0;
  bool converged = false;
  bool covariance_ok = false;
  std::array<std::optional<double>, 6> sigma;  // radians / metres
  Eigen::Matrix<double, 6, 6> reduced_information = Eigen::Matrix<double, 6, 6>::Zero();
};

/// The observation σ of a box: RefinerOptions::sigma_px + sigma_box_fraction × its diagonal.
[[nodiscard]] double sigmaOf(const Box& box, const RefinerOptions& o);

/// Whether a box is cut by an image border (image_border.hpp).
[[nodiscard]] bool truncated(const Box& box, const Camera& camera, double border_px);

/// An observation of `box` in `frame` (landmark, top-edge side and knots left to the caller):
/// the box centre, its top and bottom centres, σ, the floor under the object from this frame.
[[nodiscard]] Observation observationOf(const Camera& camera, const Frame& frame, const Box& box,
                                        const RefinerOptions& o);

/// The problem: landmarks triangulated, and each observation's top-edge side decided, with
/// the mounting `body_from_camera` (the logged one at first, the current estimate when
/// rebuilt); with the drift model, the knots and priors (buildKnots). A group id below
/// `footprints.size()` takes its footprint (entries 3–5) from there (guided groups are
/// numbered by the landmark they matched); the others start at 5 cm, heading 0. Groups with
/// too few untruncated views are left out.
[[nodiscard]] Data collect(std::span<const Associations> associations, const Camera& camera,
                           const RefinerOptions& o, const Eigen::Isometry3d& body_from_camera,
                           const std::vector<LandmarkVector>& footprints = {});

// --- drift model (drift_model.cpp) ---

/// Knots every drift_knot_interval_s (at least two per episode), each episode's first held
/// (the gauge), and the priors between consecutive knots (RefinerOptions, drift model).
void buildKnots(std::span<const Associations> associations, const RefinerOptions& o, Data& data);

/// Places an observation of episode `episode` at `time_s` between its two knots.
void placeOnKnots(const Data& data, std::size_t episode, double time_s, Observation& obs);

// --- templates ---

// The residuals the refinement uses for an observation, passed to f in order: with the floor
// residual, the cuboid's box (cuboid model) or the top edge and floor contact (cylinder
// model); the box centre without it.
template <typename F>
void forEachResidual(const Observation& obs, const RefinerOptions& o, F&& f) {
  if (!o.floor_residual) {
    f(CentreResidual{obs.centre});
  } else if (o.box_model == BoxModel::kCuboid) {
    f(CuboidBoxResidual{obs.centre, obs.box, obs.floor_z_m});
  } else {
    // An object on the floor: its box spans its top edge to its nearest floor contact.
    f(TopEdgeResidual{obs.top, obs.floor_z_m, obs.top_side});
    f(FloorContactResidual{obs.bottom, obs.floor_z_m});
  }
}

// Evaluates one residual of an observation on its frame's pose — drift-corrected by the
// solution's knots when the drift model is on.
template <typename Residual>
bool evaluateOn(const Residual& residual, const Observation& obs, const Solution& s,
                const double* landmark, double* out) {
  const double* q = s.q.coeffs().data();
  const double* t = s.t.data();
  if (s.knots.empty()) return residual(q, t, landmark, out);
  return Drifting<Residual>{residual, obs.drift}(q, t, landmark, s.knots[obs.knot_a].data(),
                                                 s.knots[obs.knot_b].data(), out);
}

}  // namespace voxmatch::calib::detail
