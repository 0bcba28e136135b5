#include "voxmatch/calib/extrinsic_refiner.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "residuals.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::calib {

ObservationModel makeObservationModel(const Camera& camera,
                                      const Eigen::Isometry3d& world_from_body,
                                      const Eigen::Vector2d& observed_px, double sigma_px) {
  ObservationModel m;
  m.body_from_world_rotation = world_from_body.linear().transpose();
  m.world_from_body_translation = world_from_body.translation();
  m.fx = camera.K(0, 0);
  m.fy = camera.K(1, 1);
  m.cx = camera.K(0, 2);
  m.cy = camera.K(1, 2);
  m.distorted = camera.hasDistortion();
  m.k = camera.distortion;
  m.observed_px = observed_px;
  m.sigma_px = sigma_px;
  return m;
}

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kInitialRadiusM = 0.05;

// EigenQuaternionManifold with some tangent axes held at zero. Ceres' quaternion tangent is
// the left (body-frame) rotation vector at half angle, so tangent axis i is body axis i.
class HeldAxesQuaternionManifold final : public ceres::Manifold {
 public:
  explicit HeldAxesQuaternionManifold(std::vector<int> free) : free_(std::move(free)) {}
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return static_cast<int>(free_.size()); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    double full[3] = {0, 0, 0};
    for (std::size_t i = 0; i < free_.size(); ++i) full[free_[i]] = delta[i];
    return base_.Plus(x, full, x_plus_delta);
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    double full[12];
    if (!base_.PlusJacobian(x, full)) return false;  // 4 × 3, row major
    const int k = TangentSize();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < k; ++c) jacobian[r * k + c] = full[r * 3 + free_[c]];
    }
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    double full[3];
    if (!base_.Minus(y, x, full)) return false;
    for (std::size_t i = 0; i < free_.size(); ++i) y_minus_x[i] = full[free_[i]];
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    double full[12];
    if (!base_.MinusJacobian(x, full)) return false;  // 3 × 4, row major
    for (std::size_t i = 0; i < free_.size(); ++i) {
      for (int c = 0; c < 4; ++c) jacobian[i * 4 + c] = full[free_[i] * 4 + c];
    }
    return true;
  }

 private:
  std::vector<int> free_;
  ceres::EigenQuaternionManifold base_;
};

struct Observation {
  std::size_t landmark = 0;
  ObservationModel centre;
  ObservationModel bottom;
  ObservationModel top;    ///< the box's top centre
  double top_side = -1.0;  ///< −1: the top edge in view is the near one (camera below the top)
  double floor_z_m = 0.0;  ///< the floor under the object, as seen from this frame
};

struct Data {
  // Initial landmarks: centre triangulated with the nominal extrinsic, footprint radius 5 cm.
  std::vector<Eigen::Vector4d> landmarks;
  std::vector<Observation> observations;
};

double sigmaOf(const Box& box, const RefinerOptions& o) {
  return o.sigma_px + o.sigma_box_fraction * std::hypot(box.width(), box.height());
}

bool truncated(const Box& box, const Camera& camera, double border_px) {
  return box.x_min <= border_px || box.y_min <= border_px ||
         box.x_max >= camera.width_px - border_px || box.y_max >= camera.height_px - border_px;
}

// Least-squares point closest to the rays c + s d (d unit); std::nullopt when ill-conditioned.
std::optional<Eigen::Vector3d> triangulate(const std::vector<Eigen::Vector3d>& centres,
                                           const std::vector<Eigen::Vector3d>& directions) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Matrix3d p =
        Eigen::Matrix3d::Identity() - directions[i] * directions[i].transpose();
    a += p;
    b += p * centres[i];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(a);
  if (!(eigen.eigenvalues()(0) > 1e-4 * static_cast<double>(centres.size()))) return std::nullopt;
  return a.ldlt().solve(b);
}

Data collect(std::span<const Associations> associations, const Camera& camera,
             const RefinerOptions& o) {
  Data data;
  const Eigen::Matrix3d k_inverse = camera.K.inverse();
  for (const Associations& a : associations) {
    const Episode& e = *a.episode;
    // Usable detections by group, in detection order (deterministic).
    std::map<std::size_t, std::vector<std::size_t>> by_group;
    for (std::size_t d = 0; d < e.detections().size(); ++d) {
      // (Ground truth, where a dataset has it, is not looked at: the refinement sees what a
      // fleet sees.)
      if (truncated(e.detections()[d].box_px, camera, o.border_px)) continue;
      by_group[a.group[d]].push_back(d);
    }
    for (const auto& [group, members] : by_group) {
      // One detection per frame: a group with two boxes in one frame is ambiguous there.
      std::map<std::size_t, int> per_frame;
      for (const std::size_t d : members) ++per_frame[*e.frameIndex(e.detections()[d].frame_id)];
      std::vector<std::size_t> used;
      for (const std::size_t d : members) {
        if (per_frame[*e.frameIndex(e.detections()[d].frame_id)] == 1) used.push_back(d);
      }
      if (static_cast<int>(used.size()) < o.min_observations) continue;
      std::vector<Eigen::Vector3d> centres, directions;
      Eigen::AlignedBox3d spread;
      for (const std::size_t d : used) {
        const Detection& det = e.detections()[d];
        const Eigen::Isometry3d world_from_camera = e.worldFromCamera(e.frame(det.frame_id));
        const Eigen::Vector2d centre = camera.undistort(det.box_px.center());
        centres.push_back(world_from_camera.translation());
        directions.push_back(
            (world_from_camera.linear() * (k_inverse * centre.homogeneous())).normalized());
        spread.extend(centres.back());
      }
      if (spread.sizes().norm() < o.min_baseline_m) continue;
      const auto landmark = triangulate(centres, directions);
      if (!landmark) continue;
      bool in_front = true;
      for (std::size_t i = 0; i < centres.size(); ++i) {
        in_front = in_front && directions[i].dot(*landmark - centres[i]) > 0.0;
      }
      if (!in_front) continue;
      // Every observation must be evaluable at the start (Ceres stops when the first
      // evaluation fails): the centre and its floor point well in front of each camera.
      for (const std::size_t d : used) {
        const Detection& det = e.detections()[d];
        const Frame& f = e.frame(det.frame_id);
        const Eigen::Isometry3d camera_from_world = e.worldFromCamera(f).inverse();
        const Eigen::Vector3d floor_point(landmark->x(), landmark->y(),
                                          f.floorZ(o.floor_z_m, o.floor_below_body));
        in_front = in_front && (camera_from_world * *landmark).z() > 0.05 &&
                   (camera_from_world * floor_point).z() > 0.05;
      }
      if (!in_front) continue;
      const std::size_t index = data.landmarks.size();
      data.landmarks.emplace_back(landmark->x(), landmark->y(), landmark->z(), kInitialRadiusM);
      for (const std::size_t d : used) {
        const Detection& det = e.detections()[d];
        const Frame& frame = e.frame(det.frame_id);
        const Eigen::Isometry3d& world_from_body = frame.world_from_body;
        const double sigma = sigmaOf(det.box_px, o);
        Observation obs;
        obs.landmark = index;
        obs.centre = makeObservationModel(camera, world_from_body, det.box_px.center(), sigma);
        obs.top = makeObservationModel(
            camera, world_from_body,
            Eigen::Vector2d(0.5 * (det.box_px.x_min + det.box_px.x_max), det.box_px.y_min), sigma);
        obs.bottom = makeObservationModel(
            camera, world_from_body,
            Eigen::Vector2d(0.5 * (det.box_px.x_min + det.box_px.x_max), det.box_px.y_max), sigma);
        obs.floor_z_m = frame.floorZ(o.floor_z_m, o.floor_below_body);
        const double eye_z = e.worldFromCamera(frame).translation().z();
        obs.top_side = eye_z < 2.0 * landmark->z() - obs.floor_z_m ? -1.0 : 1.0;
        data.observations.push_back(obs);
      }
    }
  }
  return data;
}

struct Solution {
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
  std::vector<Eigen::Vector4d> landmarks;
  int iterations = 0;
  bool converged = false;
  bool covariance_ok = false;
  std::array<std::optional<double>, 6> sigma;  // radians / metres
  Eigen::Matrix<double, 6, 6> reduced_information = Eigen::Matrix<double, 6, 6>::Zero();
};

// Solves with the axes in `held` fixed at the values in q, t. `fix_extrinsic` holds all six
// (landmarks only). Fills the reduced information of the extrinsic (angles in radians) when
// nothing is held, and the covariance of the free axes.
Solution solve(const Data& data, const RefinerOptions& o, Eigen::Quaterniond q0, Eigen::Vector3d t0,
               std::vector<Eigen::Vector4d> landmarks0, const std::array<bool, 6>& held,
               bool fix_extrinsic, bool want_covariance) {
  Solution s;
  s.q = q0.normalized();
  s.t = t0;
  s.landmarks = std::move(landmarks0);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::unique_ptr<ceres::LossFunction> loss;
  if (o.loss == Loss::kCauchy) {
    loss = std::make_unique<ceres::CauchyLoss>(o.loss_scale);
  } else {
    loss = std::make_unique<ceres::HuberLoss>(o.loss_scale);
  }
  double* q = s.q.coeffs().data();
  double* t = s.t.data();
  for (const Observation& obs : data.observations) {
    double* l = s.landmarks[obs.landmark].data();
    if (o.floor_residual) {
      // An object on the floor: its box spans its top edge to its nearest floor contact.
      problem.AddResidualBlock(makeTopEdgeCost(obs.top, obs.floor_z_m, obs.top_side), loss.get(), q,
                               t, l);
      problem.AddResidualBlock(makeFloorContactCost(obs.bottom, obs.floor_z_m), loss.get(), q, t,
                               l);
    } else {
      problem.AddResidualBlock(makeCentreCost(obs.centre), loss.get(), q, t, l);
    }
  }
  for (auto& l : s.landmarks) {
    if (o.floor_residual) {
      problem.SetParameterLowerBound(l.data(), 3, 0.0);
      problem.SetParameterUpperBound(l.data(), 3, o.max_footprint_radius_m);
    } else {
      problem.SetManifold(l.data(), new ceres::SubsetManifold(4, {3}));  // no radius to fit
    }
  }
  std::vector<int> free_rotation, held_translation;
  for (int i = 0; i < 3; ++i) {
    if (!held[i]) free_rotation.push_back(i);
    if (held[3 + i]) held_translation.push_back(i);
  }
  if (fix_extrinsic || free_rotation.empty()) {
    problem.SetParameterBlockConstant(q);
  } else if (free_rotation.size() == 3) {
    problem.SetManifold(q, new ceres::EigenQuaternionManifold);
  } else {
    problem.SetManifold(q, new HeldAxesQuaternionManifold(free_rotation));
  }
  if (fix_extrinsic || held_translation.size() == 3) {
    problem.SetParameterBlockConstant(t);
  } else if (!held_translation.empty()) {
    problem.SetManifold(t, new ceres::SubsetManifold(3, held_translation));
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (auto& l : s.landmarks) ordering->AddElementToGroup(l.data(), 0);
  ordering->AddElementToGroup(q, 1);
  ordering->AddElementToGroup(t, 1);
  options.linear_solver_ordering = ordering;
  options.max_num_iterations = o.max_iterations;
  // Started from the landmarks' best fit to the nominal extrinsic, the first steps change the
  // cost little: Ceres' default tolerances (1e-6 relative) stop there, before the extrinsic
  // has moved.
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  s.iterations = static_cast<int>(summary.iterations.size());
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  s.q.normalize();
  if (fix_extrinsic) return s;

  // Reduced information of the six axes (landmarks eliminated) when all are free.
  if (free_rotation.size() == 3 && held_translation.empty()) {
    ceres::Problem::EvaluateOptions eval;
    eval.parameter_blocks = {q, t};
    for (auto& l : s.landmarks) eval.parameter_blocks.push_back(l.data());
    ceres::CRSMatrix crs;
    problem.Evaluate(eval, nullptr, nullptr, nullptr, &crs);
    const std::size_t n = s.landmarks.size();
    Eigen::Matrix<double, 6, 6> hee = Eigen::Matrix<double, 6, 6>::Zero();
    const int landmark_size = o.floor_residual ? 4 : 3;  // tangent size of a landmark
    std::vector<Eigen::MatrixXd> hel(n, Eigen::MatrixXd::Zero(6, landmark_size));
    std::vector<Eigen::MatrixXd> hll(n, Eigen::MatrixXd::Zero(landmark_size, landmark_size));
    for (int r = 0; r < crs.num_rows; ++r) {
      Eigen::Matrix<double, 6, 1> je = Eigen::Matrix<double, 6, 1>::Zero();
      int landmark = -1;
      Eigen::VectorXd jl = Eigen::VectorXd::Zero(landmark_size);
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
        const int c = crs.cols[k];
        if (c < 6) {
          je(c) = crs.values[k];
        } else {
          landmark = (c - 6) / landmark_size;
          jl((c - 6) % landmark_size) = crs.values[k];
        }
      }
      hee += je * je.transpose();
      if (landmark >= 0) {
        hel[landmark] += je * jl.transpose();
        hll[landmark] += jl * jl.transpose();
      }
    }
    Eigen::Matrix<double, 6, 6> reduced = hee;
    for (std::size_t g = 0; g < n; ++g) {
      const Eigen::MatrixXd inverse = hll[g].completeOrthogonalDecomposition().pseudoInverse();
      reduced -= hel[g] * inverse * hel[g].transpose();
    }
    // Tangent rotation δ is half the angle: information per radian is a quarter.
    Eigen::Matrix<double, 6, 1> scale;
    scale << 0.5, 0.5, 0.5, 1, 1, 1;
    s.reduced_information = scale.asDiagonal() * reduced * scale.asDiagonal();
  }

  if (want_covariance) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = ceres::DENSE_SVD;
    covariance_options.null_space_rank = 0;
    covariance_options.num_threads = 1;
    ceres::Covariance covariance(covariance_options);
    std::vector<const double*> blocks;
    if (!problem.IsParameterBlockConstant(q)) blocks.push_back(q);
    if (!problem.IsParameterBlockConstant(t)) blocks.push_back(t);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (const double* a : blocks) {
      for (const double* b : blocks) pairs.emplace_back(a, b);
    }
    if (!blocks.empty() && covariance.Compute(pairs, &problem)) {
      const int size =
          static_cast<int>(free_rotation.size()) + 3 - static_cast<int>(held_translation.size()) -
          (problem.IsParameterBlockConstant(q) ? static_cast<int>(free_rotation.size()) : 0);
      Eigen::MatrixXd cov(size, size);
      if (covariance.GetCovarianceMatrixInTangentSpace(blocks, cov.data())) {
        s.covariance_ok = true;
        int index = 0;
        if (!problem.IsParameterBlockConstant(q)) {
          for (const int axis : free_rotation) {
            s.sigma[axis] = 2.0 * std::sqrt(std::max(0.0, cov(index, index)));
            ++index;
          }
        }
        for (int axis = 0; axis < 3; ++axis) {
          if (held[3 + axis]) continue;
          s.sigma[3 + axis] = std::sqrt(std::max(0.0, cov(index, index)));
          ++index;
        }
      }
    }
  }
  return s;
}

// Axes to hold: greedily the axis whose marginal σ (scaled by its limit) is worst, until every
// remaining one is within its limit.
std::array<bool, 6> unobservableAxes(const Eigen::Matrix<double, 6, 6>& information,
                                     const RefinerOptions& o) {
  std::array<bool, 6> held{};
  Eigen::Matrix<double, 6, 1> limit;
  const double r = o.max_observable_sigma_deg * kDeg, m = o.max_observable_sigma_m;
  limit << r, r, r, m, m, m;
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

// RMS pixel error of the residuals the refinement uses: top edge and floor contact with the
// floor residual, box centre without it.
double rmsPx(const Data& data, const RefinerOptions& o, const Eigen::Quaterniond& q,
             const Eigen::Vector3d& t, const std::vector<Eigen::Vector4d>& landmarks) {
  double sum = 0.0;
  std::size_t count = 0;
  const auto add = [&](const auto& functor, const ObservationModel& m, const double* landmark) {
    double r[2];
    if (!functor(q.coeffs().data(), t.data(), landmark, r)) return;
    sum += (r[0] * r[0] + r[1] * r[1]) * m.sigma_px * m.sigma_px;
    ++count;
  };
  for (const Observation& obs : data.observations) {
    const double* l = landmarks[obs.landmark].data();
    if (o.floor_residual) {
      add(TopEdgeResidual{obs.top, obs.floor_z_m, obs.top_side}, obs.top, l);
      add(FloorContactResidual{obs.bottom, obs.floor_z_m}, obs.bottom, l);
    } else {
      add(CentreResidual{obs.centre}, obs.centre, l);
    }
  }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

}  // namespace

void RefinerOptions::validate() const {
  const auto fmt = [](double v) { return io::formatDouble(v); };
  if (!std::isfinite(floor_z_m)) throw OptionError("floor_z_m", "must be finite", fmt(floor_z_m));
  if (!std::isfinite(max_footprint_radius_m) || !(max_footprint_radius_m > 0.0) ||
      max_footprint_radius_m > 10.0) {
    throw OptionError("max_footprint_radius_m", "must be in (0, 10] m",
                      fmt(max_footprint_radius_m));
  }
  if (!std::isfinite(sigma_px) || !(sigma_px > 0.0)) {
    throw OptionError("sigma_px", "must be positive", fmt(sigma_px));
  }
  if (!std::isfinite(sigma_box_fraction) || sigma_box_fraction < 0.0) {
    throw OptionError("sigma_box_fraction", "must be >= 0", fmt(sigma_box_fraction));
  }
  if (!std::isfinite(loss_scale) || !(loss_scale > 0.0)) {
    throw OptionError("loss_scale", "must be positive", fmt(loss_scale));
  }
  if (!std::isfinite(border_px) || border_px < 0.0) {
    throw OptionError("border_px", "must be >= 0", fmt(border_px));
  }
  if (min_observations < 2) {
    throw OptionError("min_observations", "must be >= 2", std::to_string(min_observations));
  }
  if (min_landmarks < 1) {
    throw OptionError("min_landmarks", "must be >= 1", std::to_string(min_landmarks));
  }
  if (!std::isfinite(min_baseline_m) || min_baseline_m < 0.0) {
    throw OptionError("min_baseline_m", "must be >= 0", fmt(min_baseline_m));
  }
  if (!std::isfinite(max_observable_sigma_deg) || !(max_observable_sigma_deg > 0.0)) {
    throw OptionError("max_observable_sigma_deg", "must be positive",
                      fmt(max_observable_sigma_deg));
  }
  if (!std::isfinite(max_observable_sigma_m) || !(max_observable_sigma_m > 0.0)) {
    throw OptionError("max_observable_sigma_m", "must be positive", fmt(max_observable_sigma_m));
  }
  if (max_iterations < 1) {
    throw OptionError("max_iterations", "must be >= 1", std::to_string(max_iterations));
  }
}

Eigen::Vector3d rotationDeltaBody(const Eigen::Isometry3d& nominal,
                                  const Eigen::Isometry3d& estimate) {
  const Eigen::AngleAxisd delta(Eigen::Matrix3d(estimate.linear() * nominal.linear().transpose()));
  return delta.angle() * delta.axis();
}

RefinementResult refineExtrinsic(std::span<const Associations> associations,
                                 const RefinerOptions& options) {
  options.validate();
  RefinementResult result;
  if (associations.empty() || associations.front().episode == nullptr) {
    result.failure = "no episodes";
    return result;
  }
  for (const Associations& a : associations) {
    if (a.episode == nullptr || a.group.size() != a.episode->detections().size()) {
      throw std::invalid_argument("refineExtrinsic: one group per detection is required");
    }
  }
  const Camera& camera = associations.front().episode->camera();
  result.nominal = camera.body_from_camera;
  result.refined = camera.body_from_camera;
  const Data data = collect(associations, camera, options);
  result.landmarks = data.landmarks.size();
  result.observations = data.observations.size();
  result.residual_blocks = data.observations.size() * (options.floor_residual ? 2 : 1);
  if (static_cast<int>(data.landmarks.size()) < options.min_landmarks) {
    result.failure = "too few objects: " + std::to_string(data.landmarks.size()) +
                     " landmarks with >= " + std::to_string(options.min_observations) +
                     " untruncated views (" + std::to_string(options.min_landmarks) + " needed)";
    return result;
  }
  const Eigen::Quaterniond q_nominal(camera.body_from_camera.linear());
  const Eigen::Vector3d t_nominal = camera.body_from_camera.translation();
  // The nominal extrinsic's best fit (landmarks only), then everything free.
  const Solution before =
      solve(data, options, q_nominal, t_nominal, data.landmarks, {}, true, false);
  result.rms_before_px = rmsPx(data, options, q_nominal, t_nominal, before.landmarks);
  const Solution all_free =
      solve(data, options, q_nominal, t_nominal, before.landmarks, {}, false, false);
  result.held = unobservableAxes(all_free.reduced_information, options);
  // Again with the unobservable axes held at nominal (or, when none is, from the first
  // solution), now with the covariance.
  const bool any_held =
      std::any_of(result.held.begin(), result.held.end(), [](bool h) { return h; });
  const Solution s = any_held ? solve(data, options, q_nominal, t_nominal, before.landmarks,
                                      result.held, false, true)
                              : solve(data, options, all_free.q, all_free.t, all_free.landmarks,
                                      result.held, false, true);
  result.iterations = all_free.iterations + (any_held ? s.iterations : 0);
  result.converged = s.converged;
  result.covariance_ok = s.covariance_ok;
  result.refined = Eigen::Isometry3d::Identity();
  result.refined.linear() = s.q.toRotationMatrix();
  result.refined.translation() = s.t;
  result.rms_after_px = rmsPx(data, options, s.q, s.t, s.landmarks);
  const Eigen::Vector3d rotation = rotationDeltaBody(result.nominal, result.refined);
  const Eigen::Vector3d translation = s.t - t_nominal;
  for (int i = 0; i < 6; ++i) {
    if (result.held[i]) continue;
    result.delta[i] = i < 3 ? rotation(i) / kDeg : translation(i - 3);
    if (s.sigma[i]) result.sigma[i] = i < 3 ? *s.sigma[i] / kDeg : *s.sigma[i];
  }
  return result;
}

}  // namespace voxmatch::calib
