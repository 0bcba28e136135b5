#include "voxmatch/calib/extrinsic_refiner.hpp"

#include <ceres/ceres.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#include "guided_matching.hpp"
#include "observability.hpp"
#include "problem.hpp"
#include "residuals.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/image_border.hpp"
#include "voxmatch/core/threads.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::calib {

ObservationModel makeObservationModel(const Camera& camera,
                                      const Eigen::Isometry3d& world_from_body,
                                      const Eigen::Vector2d& observed_px, double sigma_px) {
  ObservationModel m;
  m.body_from_world_rotation = world_from_body.linear().transpose();
  m.world_from_body_translation = world_from_body.translation();
  m.intrinsics = camera.intrinsics();
  m.observed_px = observed_px;
  m.sigma_px = sigma_px;
  return m;
}

using namespace detail;  // NOLINT: the refiner's private parts (problem.hpp and siblings)

namespace {

constexpr int kHeadingStarts = 3;         // cuboid headings 0°, 30°, 60° (fitLandmarks)
constexpr double kHeadingPriorRad = 2.0;  // σ of a cuboid's heading prior (FootprintPrior)
constexpr int kPolishPasses = 3;          // polishLandmarks after the solve, at most
constexpr int kVerifyPasses = 3;          // dropDisagreeing and a solve, at most
// Solver iterations of a leave-one-out solve, which starts at the estimate with one landmark
// gone: its pull is wanted to a few per cent, not to the last digit of the estimate.
constexpr int kLeaveOneOutIterations = 20;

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

// The refinement's robust loss (RefinerOptions::loss, loss_scale).
std::unique_ptr<ceres::LossFunction> makeLoss(const RefinerOptions& o) {
  if (o.loss == Loss::kCauchy) return std::make_unique<ceres::CauchyLoss>(o.loss_scale);
  return std::make_unique<ceres::HuberLoss>(o.loss_scale);
}

// The refinement's loss applied to each box edge on its own (RefinerOptions::edge_wise_loss).
EdgeLoss edgeLoss(const RefinerOptions& o) { return {o.loss == Loss::kHuber, o.loss_scale}; }

// Whether residual R gets the loss edge by edge (EdgeWise, no Ceres loss): the cuboid's box
// when RefinerOptions::lossPerEdge().
template <typename R>
bool edgeWise(const RefinerOptions& o) {
  return std::is_same_v<R, CuboidBoxResidual> && o.lossPerEdge();
}

// The floor residual read through the cuboid model: footprint prior, heading starts.
bool usesCuboid(const RefinerOptions& o) {
  return o.floor_residual && o.box_model == BoxModel::kCuboid;
}

// `v` to 9 significant digits. The covariance's last bits depend on the order in which the
// linear-algebra libraries sum (which can follow the heap's layout), so the σ a result gives
// is rounded well above them: the same data then give the same σ in any process.
double significant(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", v);
  return std::strtod(text, nullptr);
}

// RefinerOptions::sparse_linear_algebra, where Ceres has SuiteSparse (Debian's has).
bool useSparse(const RefinerOptions& o) {
  return o.sparse_linear_algebra &&
         ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE);
}

// The landmark's parameters that its residuals read (tangent size of its block): 3 for the
// centre residual, 4 for the cylinder model, 6 for the cuboid.
int landmarkSize(const RefinerOptions& o) {
  if (!o.floor_residual) return 3;
  return usesCuboid(o) ? 6 : 4;
}

// The columns of a solve's Jacobian for reducedInformation.
InformationLayout layoutOf(const Data& data, const std::vector<std::size_t>& knot_columns,
                           int landmark_size) {
  InformationLayout layout;
  for (const EpisodeKnots& k : data.episode_knots) layout.episode_first_knot.push_back(k.first);
  layout.knot_columns = knot_columns;
  layout.landmark_episode = data.episode_knots.empty()
                                ? std::vector<std::size_t>(data.landmarks.size(), 0)
                                : data.landmark_episode;
  layout.landmark_size = landmark_size;
  return layout;
}

// What a solve starts from and what it may move.
struct SolveRequest {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  std::vector<LandmarkVector> landmarks;
  std::vector<Eigen::Vector3d> knots;  ///< fewer than the data's: the rest start at zero drift
  /// Only the landmarks move: the costs are LandmarkOnly, and q, t and the knots are not
  /// parameter blocks.
  bool landmarks_only = false;
  std::array<bool, 6> held{};  ///< axes held at q, t (when the extrinsic moves)
  bool covariance = false;     ///< compute the covariance of the free axes
  int max_iterations = 0;      ///< 0: RefinerOptions::max_iterations
};

// A solve from (q, t, landmarks, knots), everything free.
SolveRequest startingAt(const Eigen::Quaterniond& q, const Eigen::Vector3d& t,
                        std::vector<LandmarkVector> landmarks,
                        std::vector<Eigen::Vector3d> knots = {}) {
  SolveRequest r;
  r.q = q;
  r.t = t;
  r.landmarks = std::move(landmarks);
  r.knots = std::move(knots);
  return r;
}

// The same with only the landmarks free.
SolveRequest landmarksOnly(SolveRequest r) {
  r.landmarks_only = true;
  return r;
}

// Solves as requested. Fills the reduced information of the extrinsic (angles in radians)
// when nothing is held, and with `covariance` the covariance of the free axes.
Solution solve(const Data& data, const RefinerOptions& o, SolveRequest request) {
  const bool fix_extrinsic = request.landmarks_only;
  const std::array<bool, 6>& held = request.held;
  const bool want_covariance = request.covariance;
  Solution s;
  s.q = request.q.normalized();
  s.t = request.t;
  s.landmarks = std::move(request.landmarks);
  s.knots = std::move(request.knots);
  s.knots.resize(data.knot_anchors.size(), Eigen::Vector3d::Zero());
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const std::unique_ptr<ceres::LossFunction> loss = makeLoss(o);
  double* q = s.q.coeffs().data();
  double* t = s.t.data();
  const bool drift = !data.knot_anchors.empty();
  for (const Observation& obs : data.observations) {
    double* l = s.landmarks[obs.landmark].data();
    const auto add = [&](const auto& residual, ceres::LossFunction* block_loss) {
      if (fix_extrinsic) {
        using R = std::decay_t<decltype(residual)>;
        LandmarkOnly<R> held_cost;
        held_cost.residual = residual;
        std::copy_n(q, 4, held_cost.q.begin());
        std::copy_n(t, 3, held_cost.t.begin());
        if (drift) {
          held_cost.drifting = true;
          held_cost.drift = obs.drift;
          std::copy_n(s.knots[obs.knot_a].data(), 3, held_cost.knot_a.begin());
          std::copy_n(s.knots[obs.knot_b].data(), 3, held_cost.knot_b.begin());
        }
        problem.AddResidualBlock(makeLandmarkCost(held_cost), block_loss, l);
      } else if (drift) {
        problem.AddResidualBlock(makeDriftingCost(residual, obs.drift), block_loss, q, t, l,
                                 s.knots[obs.knot_a].data(), s.knots[obs.knot_b].data());
      } else {
        problem.AddResidualBlock(makeCost(residual), block_loss, q, t, l);
      }
    };
    forEachResidual(obs, o, [&](const auto& residual) {
      using R = std::decay_t<decltype(residual)>;
      if constexpr (std::is_same_v<R, CuboidBoxResidual>) {
        if (edgeWise<R>(o)) {
          add(EdgeWise<R>{residual, edgeLoss(o)}, nullptr);
          return;
        }
      }
      add(residual, loss.get());
    });
  }
  if (usesCuboid(o)) {
    for (std::size_t l = 0; l < s.landmarks.size(); ++l) {
      if (!problem.HasParameterBlock(s.landmarks[l].data())) continue;
      const LandmarkVector& initial = data.landmarks[l];
      problem.AddResidualBlock(makeFootprintPriorCost({initial(3), initial(4), initial(5),
                                                       o.max_footprint_radius_m, kHeadingPriorRad}),
                               nullptr, s.landmarks[l].data());
    }
  }
  for (const KnotPrior& prior : fix_extrinsic ? std::span<const KnotPrior>{} : data.priors) {
    problem.AddResidualBlock(makeDriftPriorCost(prior.cost), nullptr, s.knots[prior.a].data(),
                             s.knots[prior.b].data());
  }
  std::vector<std::size_t> free_knots;
  for (std::size_t k = 0; k < s.knots.size(); ++k) {
    if (!problem.HasParameterBlock(s.knots[k].data())) continue;  // none with fix_extrinsic
    if (data.knot_held[k]) {
      problem.SetParameterBlockConstant(s.knots[k].data());
    } else {
      free_knots.push_back(k);
    }
  }
  for (auto& l : s.landmarks) {
    const int size = landmarkSize(o);
    for (int i = 3; i < std::min(size, 5); ++i) {
      problem.SetParameterLowerBound(l.data(), i, 0.0);
      problem.SetParameterUpperBound(l.data(), i, o.max_footprint_radius_m);
    }
    if (size < 6) {  // entries the residuals do not read
      std::vector<int> unused;
      for (int i = size; i < 6; ++i) unused.push_back(i);
      problem.SetManifold(l.data(), new ceres::SubsetManifold(6, unused));
    }
  }
  std::vector<int> free_rotation, held_translation;
  for (int i = 0; i < 3; ++i) {
    if (!held[i]) free_rotation.push_back(i);
    if (held[3 + i]) held_translation.push_back(i);
  }
  // With fix_extrinsic neither q nor t is a parameter block: the costs hold them.
  if (!fix_extrinsic) {
    if (free_rotation.empty()) {
      problem.SetParameterBlockConstant(q);
    } else if (free_rotation.size() == 3) {
      problem.SetManifold(q, new ceres::EigenQuaternionManifold);
    } else {
      problem.SetManifold(q, new HeldAxesQuaternionManifold(free_rotation));
    }
    if (held_translation.size() == 3) {
      problem.SetParameterBlockConstant(t);
    } else if (!held_translation.empty()) {
      problem.SetManifold(t, new ceres::SubsetManifold(3, held_translation));
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = useSparse(o) ? ceres::SPARSE_SCHUR : ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (auto& l : s.landmarks) ordering->AddElementToGroup(l.data(), 0);
  if (!fix_extrinsic) {
    ordering->AddElementToGroup(q, 1);
    ordering->AddElementToGroup(t, 1);
  }
  for (auto& k : s.knots) {
    if (problem.HasParameterBlock(k.data())) ordering->AddElementToGroup(k.data(), 1);
  }
  options.linear_solver_ordering = ordering;
  options.max_num_iterations =
      request.max_iterations > 0 ? request.max_iterations : o.max_iterations;
  // Started from the landmarks' best fit to the nominal extrinsic, the first steps change the
  // cost little: Ceres' default tolerances (1e-6 relative) stop there, before the extrinsic
  // has moved.
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  if (fix_extrinsic) {
    // Landmarks only: each is a small independent fit, and a cuboid's piecewise-smooth cost
    // (its extreme corners change) keeps taking steps too small to matter at 1e-12.
    options.function_tolerance = 1e-8;
    options.parameter_tolerance = 1e-8;
  }
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  s.iterations = static_cast<int>(summary.iterations.size());
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  s.q.normalize();
  if (fix_extrinsic) return s;

  // Reduced information of the six axes (landmarks and drift eliminated) when all are free.
  if (free_rotation.size() == 3 && held_translation.empty()) {
    ceres::Problem::EvaluateOptions eval;
    eval.parameter_blocks = {q, t};
    for (const std::size_t k : free_knots) eval.parameter_blocks.push_back(s.knots[k].data());
    for (auto& l : s.landmarks) eval.parameter_blocks.push_back(l.data());
    ceres::CRSMatrix crs;
    problem.Evaluate(eval, nullptr, nullptr, nullptr, &crs);
    const Eigen::Matrix<double, 6, 6> reduced =
        reducedInformation(crs, layoutOf(data, free_knots, landmarkSize(o)));
    // Tangent rotation δ is half the angle: information per radian is a quarter.
    Eigen::Matrix<double, 6, 1> scale;
    scale << 0.5, 0.5, 0.5, 1, 1, 1;
    s.reduced_information = scale.asDiagonal() * reduced * scale.asDiagonal();
  }

  if (want_covariance) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = useSparse(o) ? ceres::SPARSE_QR : ceres::DENSE_SVD;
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

// Each landmark's robustified cost: Σ ρ(‖r‖²) over its observations (residuals in whitened
// units, the refinement's loss), at solution `s`.
std::vector<double> landmarkCosts(const Data& data, const RefinerOptions& o, const Solution& s) {
  const std::unique_ptr<ceres::LossFunction> loss = makeLoss(o);
  std::vector<double> cost(s.landmarks.size(), 0.0);
  for (const Observation& obs : data.observations) {
    forEachResidual(obs, o, [&](const auto& residual) {
      std::array<double, std::decay_t<decltype(residual)>::kSize> r;
      if (!evaluateOn(residual, obs, s, s.landmarks[obs.landmark].data(), r.data())) {
        cost[obs.landmark] = std::numeric_limits<double>::infinity();
        return;
      }
      double rho[3];
      if (edgeWise<std::decay_t<decltype(residual)>>(o)) {
        for (const double v : r) {
          loss->Evaluate(v * v, rho);
          cost[obs.landmark] += rho[0];
        }
        return;
      }
      double squared = 0.0;
      for (const double v : r) squared += v * v;
      loss->Evaluate(squared, rho);
      cost[obs.landmark] += rho[0];
    });
  }
  return cost;
}

// The landmarks' best fit with the extrinsic and the drift held (`solve` with fix_extrinsic).
// A cuboid's heading has local minima (its box changes little as a near-square footprint
// turns), so with the cuboid model the fit starts from kHeadingStarts headings and each
// landmark keeps its best — the landmarks are independent once the rest is held.
Solution fitLandmarks(const Data& data, const RefinerOptions& o, const Eigen::Quaterniond& q,
                      const Eigen::Vector3d& t, const std::vector<LandmarkVector>& landmarks0,
                      const std::vector<Eigen::Vector3d>& knots) {
  Solution best = solve(data, o, landmarksOnly(startingAt(q, t, landmarks0, knots)));
  if (!usesCuboid(o)) return best;
  std::vector<double> best_cost = landmarkCosts(data, o, best);
  for (int start = 1; start < kHeadingStarts; ++start) {
    std::vector<LandmarkVector> turned = landmarks0;
    for (LandmarkVector& l : turned) l(5) += start * (M_PI / 2) / kHeadingStarts;
    const Solution other = solve(data, o, landmarksOnly(startingAt(q, t, turned, knots)));
    const std::vector<double> cost = landmarkCosts(data, o, other);
    for (std::size_t l = 0; l < cost.size(); ++l) {
      if (cost[l] < best_cost[l]) {
        best_cost[l] = cost[l];
        best.landmarks[l] = other.landmarks[l];
      }
    }
  }
  return best;
}

// A landmark can settle in a footprint mode (a heading) that the extrinsic's first estimates
// favoured and the refined one does not. Refits every landmark from kHeadingStarts headings at
// `s` (extrinsic and drift held); when one finds a lower cost, solves everything again from
// there. std::nullopt when nothing improves.
std::optional<Solution> polishLandmarks(const Data& data, const RefinerOptions& o,
                                        const Solution& s) {
  if (!usesCuboid(o)) return std::nullopt;
  const std::vector<double> cost = landmarkCosts(data, o, s);
  const Solution refit = fitLandmarks(data, o, s.q, s.t, s.landmarks, s.knots);
  const std::vector<double> refit_cost = landmarkCosts(data, o, refit);
  bool improved = false;
  for (std::size_t l = 0; l < cost.size(); ++l) {
    improved = improved || refit_cost[l] < cost[l] - 1e-6 * (1.0 + cost[l]);
  }
  if (!improved) return std::nullopt;
  return solve(data, o, startingAt(s.q, s.t, refit.landmarks, s.knots));
}

// An observation's errors at `s` over the residuals the refinement uses (top edge and floor
// contact, the cuboid's box edges, or the box centre), those that can be evaluated: squared
// in whitened units and in pixels, and how many image points they are (two box edges count as
// one); `evaluable` when every one could be. The pixel sum continues `px2` (a running sum over
// a landmark's observations, added to term by term).
struct ObservationError {
  bool evaluable = true;
  double whitened2 = 0.0;
  double px2 = 0.0;
  std::size_t points = 0;
};
ObservationError errorOf(const Observation& obs, const RefinerOptions& o, const Solution& s,
                         double px2 = 0.0) {
  ObservationError e;
  e.px2 = px2;
  const double* l = s.landmarks[obs.landmark].data();
  forEachResidual(obs, o, [&](const auto& residual) {
    constexpr int kSize = std::decay_t<decltype(residual)>::kSize;
    std::array<double, kSize> r;
    if (!evaluateOn(residual, obs, s, l, r.data())) {
      e.evaluable = false;
      return;
    }
    for (const double v : r) {
      e.whitened2 += v * v;
      e.px2 += v * v * residual.model.sigma_px * residual.model.sigma_px;
    }
    e.points += kSize / 2;  // pixels: an (x, y) pair, or two box edges
  });
  return e;
}

// Each landmark's squared pixel errors (errorOf), summed, and how many image points they are.
struct SquaredErrors {
  double sum_px2 = 0.0;
  std::size_t points = 0;
};
std::vector<SquaredErrors> squaredErrorsPx(const Data& data, const RefinerOptions& o,
                                           const Solution& s) {
  std::vector<SquaredErrors> out(s.landmarks.size());
  for (const Observation& obs : data.observations) {
    SquaredErrors& sum = out[obs.landmark];
    const ObservationError e = errorOf(obs, o, s, sum.sum_px2);
    sum.sum_px2 = e.px2;
    sum.points += e.points;
  }
  return out;
}

double rmsOf(const SquaredErrors& e) {
  return e.points > 0 ? std::sqrt(e.sum_px2 / static_cast<double>(e.points)) : 0.0;
}

// RMS pixel error of the residuals the refinement uses, over every landmark.
double rmsPx(const Data& data, const RefinerOptions& o, const Solution& s) {
  SquaredErrors total;
  for (const SquaredErrors& e : squaredErrorsPx(data, o, s)) {
    total.sum_px2 += e.sum_px2;
    total.points += e.points;
  }
  return rmsOf(total);
}

// Keeps the landmarks l with keep[l] and their observations, renumbered in order.
void keepLandmarks(Data& data, const std::vector<bool>& keep) {
  std::vector<std::size_t> index(data.landmarks.size(), 0);
  std::vector<LandmarkVector> landmarks;
  std::vector<std::size_t> landmark_episode;
  for (std::size_t l = 0; l < data.landmarks.size(); ++l) {
    if (!keep[l]) continue;
    index[l] = landmarks.size();
    landmarks.push_back(data.landmarks[l]);
    landmark_episode.push_back(data.landmark_episode[l]);
  }
  std::vector<Observation> observations;
  for (Observation obs : data.observations) {
    if (!keep[obs.landmark]) continue;
    obs.landmark = index[obs.landmark];
    observations.push_back(obs);
  }
  data.landmarks = std::move(landmarks);
  data.landmark_episode = std::move(landmark_episode);
  data.observations = std::move(observations);
}

// Leaves out the landmarks with an observation that cannot be evaluated at `state` (its
// extrinsic and drift, the data's own initial landmarks): Ceres stops when the first
// evaluation fails. A rebuilt problem starts from a solution, the first from the logged
// extrinsic and trajectory.
void dropUnevaluable(Data& data, const RefinerOptions& o, Solution state) {
  state.landmarks = data.landmarks;
  std::vector<bool> keep(data.landmarks.size(), true);
  for (const Observation& obs : data.observations) {
    if (!errorOf(obs, o, state).evaluable) keep[obs.landmark] = false;
  }
  keepLandmarks(data, keep);
}

// Verification: an observation whose whitened RMS at `s` (per image point) exceeds
// o.verify_gate leaves its landmark; a landmark left with fewer than o.min_observations views,
// or with fewer than half of those it had, goes (its members disagree: two objects joined, or
// an object that moved). Changes `data` and `s.landmarks` alike; returns the observations
// dropped (those of dropped landmarks included).
std::size_t dropDisagreeing(Data& data, const RefinerOptions& o, Solution& s) {
  const std::size_t n = data.landmarks.size();
  std::vector<bool> agrees(data.observations.size());
  std::vector<int> views(n, 0), agreeing(n, 0);
  for (std::size_t i = 0; i < data.observations.size(); ++i) {
    const Observation& obs = data.observations[i];
    const ObservationError e = errorOf(obs, o, s);
    agrees[i] = e.evaluable && e.points > 0 &&
                e.whitened2 <= o.verify_gate * o.verify_gate * static_cast<double>(e.points);
    ++views[obs.landmark];
    if (agrees[i]) ++agreeing[obs.landmark];
  }
  std::vector<bool> keep(n);
  std::vector<LandmarkVector> landmarks;
  for (std::size_t l = 0; l < n; ++l) {
    keep[l] = agreeing[l] >= o.min_observations && 2 * agreeing[l] >= views[l];
    if (keep[l]) landmarks.push_back(s.landmarks[l]);
  }
  std::vector<Observation> observations;
  for (std::size_t i = 0; i < data.observations.size(); ++i) {
    if (agrees[i] && keep[data.observations[i].landmark]) {
      observations.push_back(data.observations[i]);
    }
  }
  const std::size_t dropped = data.observations.size() - observations.size();
  data.observations = std::move(observations);
  keepLandmarks(data, keep);
  s.landmarks = std::move(landmarks);
  return dropped;
}

// The estimate of `s` less the nominal on each axis not held: degrees about the body axes,
// metres along them.
AxisValues deltasOf(const Eigen::Isometry3d& nominal, const Solution& s,
                    const std::array<bool, 6>& held) {
  const Eigen::Vector3d rotation = rotationDeltaBody(nominal, makeRigid(s.q, s.t));
  const Eigen::Vector3d translation = s.t - nominal.translation();
  AxisValues delta;
  for (int i = 0; i < 6; ++i) {
    if (!held[i]) delta[i] = i < 3 ? rotation(i) / kDeg : translation(i - 3);
  }
  return delta;
}

// Leave-one-out: for each landmark, the deltas of the problem solved without it (its
// observations and its footprint prior gone), from `s` with the same axes held. The solves
// are independent, run in parallel, and each is single-threaded: the same deltas for any
// number of threads.
std::vector<AxisValues> leaveOneOut(const Data& data, const RefinerOptions& o, const Solution& s,
                                    const std::array<bool, 6>& held,
                                    const Eigen::Isometry3d& nominal) {
  const std::size_t n = data.landmarks.size();
  std::vector<AxisValues> without(n);
  tbb::task_arena arena(workerThreads(o.threads));
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t left_out) {
      Data rest = data;
      std::vector<bool> keep(n, true);
      keep[left_out] = false;
      keepLandmarks(rest, keep);
      std::vector<LandmarkVector> start = s.landmarks;
      start.erase(start.begin() + static_cast<std::ptrdiff_t>(left_out));
      SolveRequest request = startingAt(s.q, s.t, std::move(start), s.knots);
      request.held = held;
      request.max_iterations = kLeaveOneOutIterations;
      without[left_out] = deltasOf(nominal, solve(rest, o, std::move(request)), held);
    });
  });
  return without;
}

// The jackknife 1σ of each axis from the leave-one-out deltas: √((n−1)/n Σ (δ₍ᵢ₎ − δ̄)²).
AxisValues jackknifeSigma(const std::vector<AxisValues>& without) {
  AxisValues sigma;
  const auto n = static_cast<double>(without.size());
  for (int i = 0; i < 6; ++i) {
    double sum = 0.0;
    bool all = !without.empty();
    for (const AxisValues& d : without) {
      all = all && d[i].has_value();
      if (d[i]) sum += *d[i];
    }
    if (!all) continue;
    const double mean = sum / n;
    double squares = 0.0;
    for (const AxisValues& d : without) squares += (*d[i] - mean) * (*d[i] - mean);
    sigma[i] = std::sqrt((n - 1.0) / n * squares);
  }
  return sigma;
}

}  // namespace

const io::OptionSchema<RefinerOptions>& refinerOptionSchema() {
  static const io::OptionSchema<RefinerOptions> schema = [] {
    using O = RefinerOptions;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const io::OptionRange positive{0.0, kInf, true, false};
    const io::OptionRange non_negative{0.0, kInf};
    io::OptionSchema<O> s;
    const auto add = [&](auto spec) { s.push_back(std::move(spec)); };
    add(io::fieldSpec("floor_residual", "floor-residual", "",
                      "objects rest on the floor: their boxes bound their floor contact", {},
                      &O::floor_residual));
    add(io::choiceSpec("box_model", "box-model",
                       "with the floor residual, how an object fills its box: cuboid or cylinder",
                       {"cuboid", "cylinder"}, &O::box_model));
    add(io::fieldSpec("floor_z_m", "floor-z", "m", "floor height in the world frame", {},
                      &O::floor_z_m));
    add(io::fieldSpec("floor_below_body", "floor-below-body", "",
                      "measure floor_z_m from each frame's body origin", {}, &O::floor_below_body));
    add(io::fieldSpec("max_footprint_radius_m", "max-footprint-radius", "m",
                      "largest distance from an object's centre to its nearest floor contact "
                      "(cars: 3)",
                      {0.0, 10.0, true, false}, &O::max_footprint_radius_m));
    add(io::fieldSpec("sigma_px", "sigma", "px", "observation noise of a box edge", positive,
                      &O::sigma_px));
    add(io::fieldSpec("sigma_box_fraction", "sigma-box-fraction", "",
                      "observation noise growing with the box diagonal", non_negative,
                      &O::sigma_box_fraction));
    add(io::choiceSpec("loss", "loss", "robust loss: cauchy or huber", {"cauchy", "huber"},
                       &O::loss));
    add(io::fieldSpec("loss_scale", "loss-scale", "", "robust loss scale, whitened units", positive,
                      &O::loss_scale));
    io::OptionSpec<O> edge_wise = io::fieldSpec(
        "edge_wise_loss", "edge-wise-loss", "",
        "cuboid model: the robust loss on each box edge by itself (off, --whole-box-loss: on "
        "the four edges together)",
        {}, &O::edge_wise_loss);
    edge_wise.off_flag = "whole-box-loss";
    add(std::move(edge_wise));
    add(io::fieldSpec("border_px", "border", "px", "a box within this of an image border is cut",
                      non_negative, &O::border_px));
    add(io::fieldSpec("min_observations", "min-observations", "",
                      "usable detections (distinct frames) a landmark needs", {2.0, kInf},
                      &O::min_observations));
    add(io::fieldSpec("min_landmarks", "min-landmarks", "",
                      "objects below which the refinement gives up", {1.0, kInf},
                      &O::min_landmarks));
    add(io::fieldSpec("min_baseline_m", "min-baseline", "m",
                      "spread of camera centres a landmark's views need", non_negative,
                      &O::min_baseline_m));
    add(io::fieldSpec("max_observable_sigma_deg", "max-observable-sigma-deg", "deg",
                      "a rotation axis with a larger 1 sigma is held", positive,
                      &O::max_observable_sigma_deg));
    add(io::fieldSpec("max_observable_sigma_m", "max-observable-sigma", "m",
                      "a translation axis with a larger 1 sigma is held", positive,
                      &O::max_observable_sigma_m));
    add(io::fieldSpec("max_iterations", "max-iterations", "", "solver iterations per solve",
                      {1.0, kInf}, &O::max_iterations));
    add(io::fieldSpec("model_drift", "drift-model", "",
                      "correct the logged trajectory by a smooth planar drift model", {},
                      &O::model_drift));
    add(io::fieldSpec("drift_knot_interval_s", "drift-knot-interval", "s",
                      "drift model: knot spacing", positive, &O::drift_knot_interval_s));
    add(io::fieldSpec("drift_position_fraction", "drift-position-fraction", "",
                      "drift model: 1 sigma of the position drift between knots, as a fraction "
                      "of the distance travelled",
                      positive, &O::drift_position_fraction));
    add(io::fieldSpec("drift_heading_deg_per_m", "drift-heading-deg-per-m", "deg/m",
                      "drift model: 1 sigma of the heading drift per metre travelled", positive,
                      &O::drift_heading_deg_per_m));
    add(io::fieldSpec("drift_turn_fraction", "drift-turn-fraction", "",
                      "drift model: 1 sigma of the heading drift per angle turned", positive,
                      &O::drift_turn_fraction));
    add(io::fieldSpec("guided_rounds", "guided-rounds", "",
                      "guided matching rounds after the first solve (0: the mined groups alone)",
                      non_negative, &O::guided_rounds));
    add(io::fieldSpec("guided_gate", "guided-gate", "",
                      "guided matching: whitened RMS within which a detection matches", positive,
                      &O::guided_gate));
    io::OptionSpec<O> drop = io::fieldSpec(
        "drop_predicted_truncated", "drop-predicted-truncated", "",
        "cuboid model: guided matching leaves out views whose predicted box nears a border "
        "(off, --keep-predicted-truncated: keeps them)",
        {}, &O::drop_predicted_truncated);
    drop.off_flag = "keep-predicted-truncated";
    add(std::move(drop));
    add(io::fieldSpec("predicted_border_sigmas", "predicted-border-sigmas", "",
                      "the margin beyond border_px, in the view's sigma", non_negative,
                      &O::predicted_border_sigmas));
    add(io::fieldSpec("sparse_linear_algebra", "sparse", "",
                      "SuiteSparse (SPARSE_SCHUR, SPARSE_QR) rather than dense solvers", {},
                      &O::sparse_linear_algebra));
    add(io::fieldSpec("verify_gate", "verify-gate", "",
                      "after the solve a view whose whitened RMS exceeds this leaves its object, "
                      "and an object left with under half its views goes (0: no verification)",
                      non_negative, &O::verify_gate));
    add(io::fieldSpec("model_sigma_deg", "model-sigma-deg", "deg",
                      "model-error term added in quadrature to each rotation axis's 1 sigma",
                      non_negative, &O::model_sigma_deg));
    add(io::fieldSpec("model_sigma_m", "model-sigma", "m",
                      "model-error term added in quadrature to each translation axis's 1 sigma",
                      non_negative, &O::model_sigma_m));
    add(io::fieldSpec("jackknife", "jackknife", "",
                      "leave each landmark out once: its pull on each axis, and the jackknife 1 "
                      "sigma the check uses when it exceeds the covariance's",
                      {}, &O::jackknife));
    return s;
  }();
  return schema;
}

void RefinerOptions::validate() const { io::checkRanges(refinerOptionSchema(), *this); }

Eigen::Vector3d rotationDeltaBody(const Eigen::Isometry3d& nominal,
                                  const Eigen::Isometry3d& estimate) {
  const Eigen::AngleAxisd delta(Eigen::Matrix3d(estimate.linear() * nominal.linear().transpose()));
  return delta.angle() * delta.axis();
}

RefinementResult refineExtrinsic(std::span<const Associations> associations,
                                 const RefinerOptions& options,
                                 const std::optional<Eigen::Isometry3d>& start) {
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
  const Eigen::Isometry3d from = start.value_or(camera.body_from_camera);
  Data data = collect(associations, camera, options, from);
  {
    // collect() checks the centre and its floor point; a cuboid's corners must be in front
    // of every camera too, at the nominal extrinsic (the residual RMS before) and the start.
    const auto keepEvaluableAt = [&](const Eigen::Isometry3d& body_from_camera) {
      Solution at;
      at.q = Eigen::Quaterniond(body_from_camera.linear());
      at.t = body_from_camera.translation();
      dropUnevaluable(data, options, at);
    };
    keepEvaluableAt(camera.body_from_camera);
    if (start) keepEvaluableAt(from);
  }
  const auto too_few = [&](const Data& d) {
    return static_cast<int>(d.landmarks.size()) < options.min_landmarks;
  };
  if (too_few(data)) {
    result.landmarks = data.landmarks.size();
    result.observations = data.observations.size();
    result.failure = "too few objects: " + std::to_string(data.landmarks.size()) +
                     " landmarks with >= " + std::to_string(options.min_observations) +
                     " untruncated views (" + std::to_string(options.min_landmarks) + " needed)";
    return result;
  }
  const Eigen::Quaterniond q_nominal(camera.body_from_camera.linear());
  const Eigen::Vector3d t_nominal = camera.body_from_camera.translation();
  // The nominal extrinsic's best fit (landmarks only, the logged trajectory), then everything
  // free from the start's.
  Solution before = fitLandmarks(data, options, q_nominal, t_nominal, data.landmarks, {});
  const Eigen::Quaterniond q_start(from.linear());
  const Solution first =
      start ? fitLandmarks(data, options, q_start, from.translation(), data.landmarks, {}) : before;
  Solution all_free =
      solve(data, options, startingAt(q_start, from.translation(), first.landmarks));
  int iterations = all_free.iterations;
  // Guided matching: every detection that matches a landmark's prediction joins it, and the
  // problem is rebuilt from those groups (the given ones only seeded the landmarks).
  for (int round = 0; round < options.guided_rounds; ++round) {
    const GuidedMatches matches = guidedGroups(associations, camera, options, data, all_free);
    std::vector<Associations> guided;
    for (std::size_t e = 0; e < associations.size(); ++e) {
      guided.push_back({associations[e].episode, matches.groups[e]});
    }
    const Eigen::Isometry3d estimate = makeRigid(all_free.q, all_free.t);
    Data rebuilt = collect(guided, camera, options, estimate, all_free.landmarks);
    dropUnevaluable(rebuilt, options, all_free);
    dropUnevaluable(rebuilt, options, before);  // the logged extrinsic and trajectory
    if (too_few(rebuilt)) break;
    const Solution fit =
        solve(rebuilt, options,
              landmarksOnly(startingAt(all_free.q, all_free.t, rebuilt.landmarks, all_free.knots)));
    all_free =
        solve(rebuilt, options, startingAt(all_free.q, all_free.t, fit.landmarks, all_free.knots));
    iterations += all_free.iterations;
    data = std::move(rebuilt);
    ++result.guided_rounds;
    result.near_border_views = matches.near_border;
  }
  // Footprint modes the early estimates favoured, left (a few passes at most: each is a
  // landmark fit from every heading and a solve).
  for (int pass = 0; pass < kPolishPasses; ++pass) {
    std::optional<Solution> polished = polishLandmarks(data, options, all_free);
    if (!polished) break;
    all_free = std::move(*polished);
    iterations += all_free.iterations;
  }
  // Verification of every landmark's members at the estimate, then the problem solved again
  // without those that disagree.
  bool verified_away = false;
  for (int pass = 0; options.verify_gate > 0.0 && pass < kVerifyPasses; ++pass) {
    Data verified = data;
    Solution kept = all_free;
    const std::size_t dropped = dropDisagreeing(verified, options, kept);
    if (dropped == 0) break;
    result.disagreeing_views += dropped;
    if (too_few(verified)) {
      result.landmarks = verified.landmarks.size();
      result.observations = verified.observations.size();
      result.failure = "too few objects agree: " + std::to_string(verified.landmarks.size()) +
                       " landmarks left after verification (" +
                       std::to_string(options.min_landmarks) + " needed)";
      return result;
    }
    all_free =
        solve(verified, options, startingAt(kept.q, kept.t, std::move(kept.landmarks), kept.knots));
    iterations += all_free.iterations;
    data = std::move(verified);
    verified_away = true;
  }
  if (result.guided_rounds > 0 || verified_away) {
    // From the refined landmarks (their footprints' headings are settled); one whose refined
    // footprint reaches behind a logged camera starts from its rebuilt initial value, which
    // is evaluable there.
    Solution start;
    start.q = q_nominal;
    start.t = t_nominal;
    start.landmarks = all_free.landmarks;
    const std::vector<double> cost = landmarkCosts(data, options, start);
    for (std::size_t l = 0; l < cost.size(); ++l) {
      if (!std::isfinite(cost[l])) start.landmarks[l] = data.landmarks[l];
    }
    before = solve(data, options, landmarksOnly(startingAt(q_nominal, t_nominal, start.landmarks)));
  }
  result.landmarks = data.landmarks.size();
  result.observations = data.observations.size();
  result.residual_blocks =
      data.observations.size() *
      (options.floor_residual && options.box_model == BoxModel::kCylinder ? 2 : 1);
  result.drift_knots = data.knot_anchors.size();
  result.rms_before_px = rmsPx(data, options, before);
  result.held =
      unobservableAxes(all_free.reduced_information, options.max_observable_sigma_deg * kDeg,
                       options.max_observable_sigma_m);
  // Again with the unobservable axes held at nominal (or, when none is, from the first
  // solution), now with the covariance.
  const bool any_held =
      std::any_of(result.held.begin(), result.held.end(), [](bool h) { return h; });
  SolveRequest last = any_held
                          ? startingAt(q_nominal, t_nominal, before.landmarks)
                          : startingAt(all_free.q, all_free.t, all_free.landmarks, all_free.knots);
  last.held = result.held;
  last.covariance = true;
  const Solution s = solve(data, options, std::move(last));
  result.iterations = iterations + (any_held ? s.iterations : 0);
  result.converged = s.converged;
  result.covariance_ok = s.covariance_ok;
  result.refined = Eigen::Isometry3d::Identity();
  result.refined.linear() = s.q.toRotationMatrix();
  result.refined.translation() = s.t;
  result.rms_after_px = rmsPx(data, options, s);
  // The largest drift correction, evaluated where the robot was at each knot.
  for (std::size_t k = 0; k < s.knots.size(); ++k) {
    result.max_drift_m = std::max(result.max_drift_m, s.knots[k].head<2>().norm());
    result.max_drift_deg = std::max(result.max_drift_deg, std::abs(s.knots[k].z()) / kDeg);
  }
  result.delta = deltasOf(result.nominal, s, result.held);
  for (int i = 0; i < 6; ++i) {
    if (!result.held[i] && s.sigma[i]) {
      result.sigma_formal[i] = significant(i < 3 ? *s.sigma[i] / kDeg : *s.sigma[i]);
    }
  }
  // Each landmark: its views, where it is, how well it fits; with the jackknife, its pull.
  const std::vector<SquaredErrors> errors = squaredErrorsPx(data, options, s);
  result.landmark_reports.resize(data.landmarks.size());
  for (std::size_t l = 0; l < data.landmarks.size(); ++l) {
    result.landmark_reports[l].episode = data.landmark_episode[l];
    result.landmark_reports[l].episode_id = associations[data.landmark_episode[l]].episode->id();
    result.landmark_reports[l].centre_world = s.landmarks[l].head<3>();
    result.landmark_reports[l].rms_px = rmsOf(errors[l]);
  }
  for (const Observation& obs : data.observations) {
    LandmarkReport& report = result.landmark_reports[obs.landmark];
    report.detections.push_back(
        associations[report.episode].episode->detections()[obs.detection].id);
  }
  if (options.jackknife && data.landmarks.size() >= 3) {
    const std::vector<AxisValues> without =
        leaveOneOut(data, options, s, result.held, result.nominal);
    for (std::size_t l = 0; l < without.size(); ++l) {
      for (int i = 0; i < 6; ++i) {
        if (result.delta[i] && without[l][i]) {
          result.landmark_reports[l].pull[i] = significant(*result.delta[i] - *without[l][i]);
        }
      }
    }
    const AxisValues jackknife = jackknifeSigma(without);
    for (int i = 0; i < 6; ++i) {
      if (jackknife[i]) result.sigma_jackknife[i] = significant(*jackknife[i]);
    }
  }
  for (int i = 0; i < 6; ++i) {
    std::optional<double> larger;
    for (const AxisValues* source : {&result.sigma_formal, &result.sigma_jackknife}) {
      if ((*source)[i]) larger = std::max(larger.value_or(0.0), *(*source)[i]);
    }
    if (!larger) continue;
    const double model = i < 3 ? options.model_sigma_deg : options.model_sigma_m;
    result.sigma[i] = significant(std::hypot(*larger, model));
  }
  return result;
}

}  // namespace voxmatch::calib
