#include "voxmatch/calib/extrinsic_refiner.hpp"

#include <ceres/gradient_checker.h>
#include <ceres/jet.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "../../src/calib/residuals.hpp"
#include "voxmatch/calib/check.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::calib {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The simulator's rig: 640×480, fx = 320, slight barrel distortion, 8 cm above the floor.
Camera vacuum() { return sim::vacuumCamera(); }

// roll, pitch, yaw (deg) about the body axes and a translation (m) applied to a mounting.
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& nominal, const Eigen::Vector3d& rpy_deg,
                            const Eigen::Vector3d& t_m) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(rpy_deg.z() * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy_deg.x() * kDeg, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Isometry3d out = nominal;
  out.linear() = r * nominal.linear();
  out.translation() = nominal.translation() + t_m;
  return out;
}

// A scene with known truth. Objects are upright cuboids 10 cm tall (half extents 2–6 cm, any
// heading) and each box is the bounding box of their 8 corners' projections (the cuboid
// model's, and what a detector boxes), or, with `Shape::kPointFootprint`, objects are 10 cm
// tall with a point footprint (the cylinder model with r = 0, centre 5 cm above the floor):
// each box is centred horizontally on the projection of the centre, its top edge passes
// through the projection of the top and its bottom edge through that of the floor point.
// Boxes are made through the *true* mounting and the true poses, with pixel noise on each
// edge. The episode logs the nominal mounting and, with `drift_deg`, poses that drift:
// rotated about the world's vertical axis by drift_deg × (time / duration) and shifted by
// drift_m along x in the same proportion.
enum class Shape { kCuboid, kPointFootprint };

struct Scene {
  Episode episode;
  std::vector<std::size_t> group;
  std::vector<Eigen::Vector3d> centres;  ///< each object's, world frame
};

Scene makeScene(const Eigen::Isometry3d& true_mounting, bool straight, std::uint32_t seed,
                double noise_px = 0.5, double drift_deg = 0.0, double drift_m = 0.0,
                Shape shape = Shape::kCuboid, double occluded_share = 0.0, bool clipped = false) {
  Camera nominal = vacuum();
  Camera truth = nominal;
  truth.body_from_camera = true_mounting;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, noise_px);
  struct Object {
    Eigen::Vector3d centre;
    double a, b, heading;
  };
  std::vector<Object> objects;
  for (int i = 0; i < 24; ++i) {
    const Eigen::Vector3d centre(straight ? 0.4 + 5.0 * u(rng) : -1.2 + 2.4 * u(rng),
                                 straight ? -0.5 + 1.0 * u(rng) : -1.2 + 2.4 * u(rng), 0.05);
    const double a = 0.02 + 0.04 * u(rng), b = 0.02 + 0.04 * u(rng), heading = M_PI * u(rng);
    objects.push_back({centre, a, b, heading});
  }
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 600; ++k) {
    if (straight) {
      poses.push_back(makeRigid(Eigen::Quaterniond::Identity(), {-1.0 + 0.01 * k, 0, 0}));
    } else {
      // Two loops of different radii, both directions of travel.
      const double a = 2 * M_PI * (k % 300) / 300.0;
      const double radius = k < 300 ? 1.6 : 0.9;
      const double dir = k < 300 ? 1.0 : -1.0;
      const Eigen::Vector3d p(radius * std::cos(dir * a), radius * std::sin(dir * a), 0);
      const double heading = dir * a + dir * M_PI / 2 + 0.6;  // looking a little inwards
      poses.push_back(
          makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ())), p));
    }
  }
  std::vector<Frame> frames;
  std::vector<Detection> dets;
  std::vector<std::size_t> group;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    const double progress = static_cast<double>(f) / static_cast<double>(poses.size());
    const Eigen::Isometry3d drift =
        makeRigid(Eigen::Quaterniond(
                      Eigen::AngleAxisd(drift_deg * kDeg * progress, Eigen::Vector3d::UnitZ())),
                  {drift_m * progress, 0, 0});
    frames.push_back({FrameId(static_cast<std::int64_t>(f)),
                      0.1 * static_cast<double>(f),
                      drift * poses[f],
                      {}});
    const Eigen::Isometry3d camera_from_world = (poses[f] * true_mounting).inverse();
    for (std::size_t l = 0; l < objects.size(); ++l) {
      const Object& o = objects[l];
      const Eigen::Vector3d pc = camera_from_world * o.centre;
      if (pc.z() < 0.2 || pc.z() > 1.5 || u(rng) > 0.3) continue;
      Box box;
      if (shape == Shape::kCuboid) {
        Eigen::AlignedBox2d image;
        bool visible = true;
        for (int i = 0; i < 8; ++i) {
          const Eigen::Vector2d local((i & 1) != 0 ? o.a : -o.a, (i & 2) != 0 ? o.b : -o.b);
          const Eigen::Vector2d xy = o.centre.head<2>() + Eigen::Rotation2Dd(o.heading) * local;
          const auto pixel = truth.project(camera_from_world *
                                           Eigen::Vector3d(xy.x(), xy.y(), (i & 4) ? 0.1 : 0.0));
          visible = visible && pixel.has_value();
          if (pixel) image.extend(*pixel);
        }
        if (!visible) continue;
        if (clipped) {
          // As a detector boxes a truncated object: at the border, then noise on each edge.
          image = image.intersection(
              Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(640, 480)));
          if (image.isEmpty()) continue;
        }
        box = {image.min().x() + n(rng), image.min().y() + n(rng), image.max().x() + n(rng),
               image.max().y() + n(rng)};
        if (occluded_share > 0.0 && u(rng) < occluded_share) {
          // Something nearer hides the object's left, right or upper 30–60 %: that edge moves
          // in, the other three stay.
          const double side = u(rng), cut = 0.3 + 0.3 * u(rng);
          if (side < 1.0 / 3) {
            box.x_min += cut * box.width();
          } else if (side < 2.0 / 3) {
            box.x_max -= cut * box.width();
          } else {
            box.y_min += cut * box.height();
          }
        }
      } else {
        const auto centre = truth.project(pc);
        const auto bottom =
            truth.project(camera_from_world * Eigen::Vector3d(o.centre.x(), o.centre.y(), 0.0));
        const auto top =
            truth.project(camera_from_world * Eigen::Vector3d(o.centre.x(), o.centre.y(), 0.1));
        if (!centre || !bottom || !top) continue;
        const double half_w = 320 * 0.05 / pc.z();
        const double cu = centre->x() + n(rng), tv = top->y() + n(rng), bv = bottom->y() + n(rng);
        box = {cu - half_w, tv, cu + half_w, bv};
      }
      if (clipped) {
        box = {std::clamp(box.x_min, 0.0, 640.0), std::clamp(box.y_min, 0.0, 480.0),
               std::clamp(box.x_max, 0.0, 640.0), std::clamp(box.y_max, 0.0, 480.0)};
        if (box.width() < 2.0 || box.height() < 2.0) continue;
      } else if (box.x_min < 5 || box.x_max > 635 || box.y_min < 5 || box.y_max > 475) {
        continue;
      }
      Detection d;
      d.id = DetectionId(static_cast<std::int64_t>(dets.size()));
      d.frame_id = FrameId(static_cast<std::int64_t>(f));
      d.box_px = box;
      d.label = "toy";
      d.object_id = ObjectId(static_cast<std::int64_t>(l));
      dets.push_back(d);
      group.push_back(l);
    }
  }
  std::vector<Eigen::Vector3d> centres;
  for (const Object& o : objects) centres.push_back(o.centre);
  return {Episode("e", nominal, frames, dets), group, centres};
}

// The estimate's largest error against the aim of 0.2° and 1 cm per axis (1: at the aim).
double worstOfAim(const Eigen::Isometry3d& truth, const RefinementResult& r) {
  const Eigen::Vector3d rotation = rotationDeltaBody(truth, r.refined).cwiseAbs() / kDeg;
  const Eigen::Vector3d translation = (r.refined.translation() - truth.translation()).cwiseAbs();
  return std::max(rotation.maxCoeff() / 0.2, translation.maxCoeff() / 0.01);
}

// The leave-one-out solves (RefinerOptions::jackknife) change no estimate, only the 1σ: they
// are off unless a test turns them on (`jackknife`).
RefinementResult refine(const Scene& s, RefinerOptions o = {}, double sigma_px = 0.5,
                        bool jackknife = false) {
  o.sigma_box_fraction = 0.0;  // the test's noise does not grow with the box
  o.sigma_px = sigma_px;
  o.jackknife = jackknife;
  const std::vector<Associations> a = {{&s.episode, s.group}};
  return refineExtrinsic(a, o);
}

// The derivative tests' observation: a box seen from a robot pose, and an extrinsic a little
// off the rig's.
struct Probe {
  Eigen::Isometry3d world_from_body = makeRigid(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())), {0.3, -0.2, 0});
  ObservationModel m =
      makeObservationModel(vacuum(), world_from_body, Eigen::Vector2d(300, 260), 1.5);
  Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 2, 3).normalized())) *
      Eigen::Quaterniond(vacuum().body_from_camera.linear());
  Eigen::Vector3d t{0.15, 0.01, 0.09};
};

TEST(Residuals, DerivativesMatchNumericOnes) {
  const Probe probe;
  const Eigen::Isometry3d& world_from_body = probe.world_from_body;
  const ObservationModel& m = probe.m;
  ceres::EigenQuaternionManifold quaternion;
  const std::vector<const ceres::Manifold*> manifolds = {&quaternion, nullptr, nullptr};
  ceres::NumericDiffOptions numeric;
  // The checker's Ridders steps start at 1 % of each parameter, across which the cuboid's
  // extreme corners change: start small.
  numeric.ridders_relative_initial_step_size = 1e-5;
  const Eigen::Quaterniond& q_off = probe.q;
  const Eigen::Vector3d& t = probe.t;
  // The eye is 9 cm up: the top edge of the first object (16 cm) is seen from below (near
  // side), that of the second (4 cm) from above (far side).
  for (const double centre_z : {0.08, 0.02}) {
    const Eigen::Vector3d centre = world_from_body * Eigen::Vector3d(0.9, 0.1, centre_z);
    // Cylinder r = 4 cm; cuboid half extents 4 and 2.5 cm turned 0.3 rad.
    LandmarkVector landmark;
    landmark << centre.x(), centre.y(), centre.z(), 0.04, 0.025, 0.3;
    const double* parameters[3] = {q_off.coeffs().data(), t.data(), landmark.data()};
    for (ceres::CostFunction* cost :
         {makeCost(CentreResidual{m}), makeCost(FloorContactResidual{m, 0.0}),
          makeCost(TopEdgeResidual{m, 0.0, centre_z > 0.045 ? -1.0 : 1.0}),
          makeCost(CuboidBoxResidual{m, {250, 350, 200, 300}, 0.0}),
          makeCost(EdgeWise<CuboidBoxResidual>{{m, {250, 350, 200, 300}, 0.0}, {false, 2.0}}),
          makeCost(EdgeWise<CuboidBoxResidual>{{m, {250, 350, 200, 300}, 0.0}, {true, 2.0}})}) {
      std::unique_ptr<ceres::CostFunction> owned(cost);
      ceres::GradientChecker checker(owned.get(), &manifolds, numeric);
      ceres::GradientChecker::ProbeResults results;
      EXPECT_TRUE(checker.Probe(parameters, 1e-7, &results)) << results.error_log;
    }
  }
}

TEST(Residuals, ProjectionMatchesTheCamera) {
  const Camera c = vacuum();
  const Eigen::Isometry3d world_from_body = makeRigid(
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ())), {1.0, 2.0, 0});
  const ObservationModel m = makeObservationModel(c, world_from_body, {0, 0}, 1.0);
  const Eigen::Vector3d p = world_from_body * Eigen::Vector3d(0.8, 0.25, 0.1);
  // (The centre residual reads only the first three entries of a landmark.)
  const Eigen::Quaterniond q(c.body_from_camera.linear());
  const Eigen::Vector3d t = c.body_from_camera.translation();
  double pixel[2];
  ASSERT_TRUE(projectWorldPoint(m, q.coeffs().data(), t.data(), p.data(), pixel));
  const auto expected = *c.project((world_from_body * c.body_from_camera).inverse() * p);
  EXPECT_NEAR(pixel[0], expected.x(), 1e-9);
  EXPECT_NEAR(pixel[1], expected.y(), 1e-9);
}

TEST(Residuals, ACuboidsBoxIsTheBoundingBoxOfItsProjectedCorners) {
  const Camera c = vacuum();
  const Eigen::Isometry3d world_from_body = makeRigid(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())), {-0.4, 0.7, 0});
  const Eigen::Isometry3d camera_from_world = (world_from_body * c.body_from_camera).inverse();
  const Eigen::Quaterniond q(c.body_from_camera.linear());
  const Eigen::Vector3d t = c.body_from_camera.translation();
  // A 12 × 6 cm footprint turned 40°, 16 cm tall (centre at 8 cm), 70 cm ahead and a little
  // to the left: seen obliquely from below its top.
  const Eigen::Vector3d centre = world_from_body * Eigen::Vector3d(0.7, 0.1, 0.08);
  const double a = 0.06, b = 0.03, psi = 40 * kDeg;
  Eigen::AlignedBox2d expected;
  for (const double da : {-a, a}) {
    for (const double db : {-b, b}) {
      for (const double z : {0.0, 0.16}) {
        const Eigen::Vector2d xy =
            centre.head<2>() + Eigen::Rotation2Dd(psi) * Eigen::Vector2d(da, db);
        expected.extend(*c.project(camera_from_world * Eigen::Vector3d(xy.x(), xy.y(), z)));
      }
    }
  }
  const ObservationModel m = makeObservationModel(c, world_from_body, {0, 0}, 2.0);
  // Observed 1 px left of, 2 px right of, 3 px above and 4 px below the prediction.
  const CuboidBoxResidual residual{m,
                                   {expected.min().x() + 1, expected.max().x() - 2,
                                    expected.min().y() + 3, expected.max().y() - 4},
                                   0.0};
  LandmarkVector landmark;
  landmark << centre.x(), centre.y(), centre.z(), a, b, psi;
  double r[4];
  ASSERT_TRUE(residual(q.coeffs().data(), t.data(), landmark.data(), r));
  EXPECT_NEAR(r[0], -0.5, 1e-9);
  EXPECT_NEAR(r[1], 1.0, 1e-9);
  EXPECT_NEAR(r[2], -1.5, 1e-9);
  EXPECT_NEAR(r[3], 2.0, 1e-9);
  // Turning the footprint by a quarter turn and swapping its extents is the same cuboid.
  LandmarkVector turned = landmark;
  turned << centre.x(), centre.y(), centre.z(), b, a, psi + M_PI / 2;
  double r_turned[4];
  ASSERT_TRUE(residual(q.coeffs().data(), t.data(), turned.data(), r_turned));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r_turned[i], r[i], 1e-9) << i;
  // A corner behind the camera: no prediction.
  LandmarkVector behind = landmark;
  behind(3) = 2.0;
  EXPECT_FALSE(residual(q.coeffs().data(), t.data(), behind.data(), r));
}

// The cuboid's box as the residual defined it before it chose its extreme corners on values:
// every corner projected as T, the first extreme of each edge kept.
template <typename T>
std::array<T, 4> boxOfAllCorners(const CuboidBoxResidual& r, const T* q, const T* t,
                                 const T* landmark) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  Eigen::Matrix<T, 3, 3> rotation;
  Vec3 translation;
  cameraFromWorld(loggedPose<T>(r.model), q, t, rotation, translation);
  const T c = cos(landmark[5]), s = sin(landmark[5]);
  const Vec3 base = rotation * Vec3(landmark[0], landmark[1], T(r.floor_z_m)) + translation;
  const Vec3 along_a = rotation * Vec3(c * landmark[3], s * landmark[3], T(0));
  const Vec3 along_b = rotation * Vec3(-s * landmark[4], c * landmark[4], T(0));
  const Vec3 up = rotation.col(2) * (T(2) * (landmark[2] - T(r.floor_z_m)));
  std::array<T, 4> box;
  for (int i = 0; i < 8; ++i) {
    Vec3 corner = base;
    corner += (i & 1) != 0 ? Vec3(along_a) : Vec3(-along_a);
    corner += (i & 2) != 0 ? Vec3(along_b) : Vec3(-along_b);
    if ((i & 4) != 0) corner += up;
    T pixel[2];
    EXPECT_TRUE(projectCameraPoint(r.model, corner, pixel));
    if (i == 0 || pixel[0] < box[0]) box[0] = pixel[0];
    if (i == 0 || pixel[0] > box[1]) box[1] = pixel[0];
    if (i == 0 || pixel[1] < box[2]) box[2] = pixel[1];
    if (i == 0 || pixel[1] > box[3]) box[3] = pixel[1];
  }
  return box;
}

TEST(Residuals, ACuboidsBoxAndDerivativesAreThoseOfItsExtremeCorners) {
  // Random cuboids around a robot, and footprints shrunk to a segment or a point, where
  // corners tie: the residual, which projects as Jets only the corners whose values contend,
  // gives the values and derivatives of the projection of all 8, to the last bit.
  const Probe probe;
  const CuboidBoxResidual residual{probe.m, {250, 350, 200, 300}, 0.0};
  using J = ceres::Jet<double, 13>;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Eigen::Vector3d centre =
        probe.world_from_body *
        Eigen::Vector3d(0.4 + 2.0 * u(rng), -1.0 + 2.0 * u(rng), 0.01 + 0.2 * u(rng));
    double extents[2] = {0.005 + 0.1 * u(rng), 0.005 + 0.1 * u(rng)};
    if (trial % 4 == 1) extents[1] = 0.0;               // a segment
    if (trial % 4 == 2) extents[0] = extents[1] = 0.0;  // a point: every corner pair ties
    const double psi = trial % 8 == 3 ? 0.0 : 2.0 * M_PI * u(rng);
    const double values[13] = {probe.q.x(), probe.q.y(), probe.q.z(), probe.q.w(), probe.t.x(),
                               probe.t.y(), probe.t.z(), centre.x(),  centre.y(),  centre.z(),
                               extents[0],  extents[1],  psi};
    J jets[13];
    for (int i = 0; i < 13; ++i) jets[i] = J(values[i], i);
    J r[4];
    if (!residual.evaluate(loggedPose<J>(residual.model), jets, jets + 4, jets + 7, r)) continue;
    const std::array<J, 4> expected = boxOfAllCorners(residual, jets, jets + 4, jets + 7);
    for (int e = 0; e < 4; ++e) {
      const J whitened = (expected[e] - J(residual.box[e])) / J(residual.model.sigma_px);
      ASSERT_EQ(r[e].a, whitened.a) << trial << " " << e;
      for (int k = 0; k < 13; ++k) ASSERT_EQ(r[e].v[k], whitened.v[k]) << trial << " " << e;
    }
    ++compared;
  }
  EXPECT_GT(compared, 300);
}

TEST(Residuals, ALandmarkOnlyCostIsTheFullCostWithTheRestHeld) {
  // The landmark fits hold the extrinsic and the drift as constants in the cost: the same
  // residuals and landmark Jacobian as the full cost, to the last bit, on the logged pose and
  // on a drift-corrected one.
  const Probe probe;
  const ObservationModel& m = probe.m;
  const Eigen::Vector3d centre = probe.world_from_body * Eigen::Vector3d(0.9, 0.1, 0.08);
  LandmarkVector landmark;
  landmark << centre.x(), centre.y(), centre.z(), 0.04, 0.025, 0.3;
  const Eigen::Vector3d knot_a(0.02, -0.01, 0.01), knot_b(-0.01, 0.03, -0.02);
  const DriftInterpolation drift{0.3, {0.1, -0.3}, {0.6, 0.2}};
  const auto compare = [&](auto residual) {
    using R = decltype(residual);
    constexpr int kSize = R::kSize;
    LandmarkOnly<R> held;
    held.residual = residual;
    std::copy_n(probe.q.coeffs().data(), 4, held.q.begin());
    std::copy_n(probe.t.data(), 3, held.t.begin());
    for (const bool drifting : {false, true}) {
      held.drifting = drifting;
      held.drift = drift;
      std::copy_n(knot_a.data(), 3, held.knot_a.begin());
      std::copy_n(knot_b.data(), 3, held.knot_b.begin());
      const std::unique_ptr<ceres::CostFunction> full(drifting ? makeDriftingCost(residual, drift)
                                                               : makeCost(residual));
      const std::unique_ptr<ceres::CostFunction> alone(makeLandmarkCost(held));
      const double* parameters[5] = {probe.q.coeffs().data(), probe.t.data(), landmark.data(),
                                     knot_a.data(), knot_b.data()};
      double r_full[kSize], r_alone[kSize], j_full[kSize * 6], j_alone[kSize * 6];
      double* jacobians_full[5] = {nullptr, nullptr, j_full, nullptr, nullptr};
      double* jacobians_alone[1] = {j_alone};
      const double* landmark_only[1] = {landmark.data()};
      ASSERT_TRUE(full->Evaluate(parameters, r_full, jacobians_full));
      ASSERT_TRUE(alone->Evaluate(landmark_only, r_alone, jacobians_alone));
      for (int i = 0; i < kSize; ++i) EXPECT_EQ(r_alone[i], r_full[i]) << i << " " << drifting;
      for (int i = 0; i < kSize * 6; ++i) {
        EXPECT_EQ(j_alone[i], j_full[i]) << i << " " << drifting;
      }
    }
  };
  compare(CentreResidual{m});
  compare(FloorContactResidual{m, 0.0});
  compare(TopEdgeResidual{m, 0.0, -1.0});
  compare(CuboidBoxResidual{m, {250, 350, 200, 300}, 0.0});
  compare(EdgeWise<CuboidBoxResidual>{{m, {250, 350, 200, 300}, 0.0}, {false, 2.0}});
}

TEST(Residuals, TheEdgeLossSquaredIsCeresLossOfTheSquaredResidual) {
  // ½ f(r)² = ½ ρ(r²) for each edge, f odd and increasing, f(r) ≈ r near 0; and the gradient
  // f f′ = ρ′(r²) r, what Ceres' loss gives ½ ρ(r²).
  for (const bool huber : {false, true}) {
    const EdgeLoss edge{huber, 2.0};
    const std::unique_ptr<ceres::LossFunction> loss =
        huber ? std::unique_ptr<ceres::LossFunction>(new ceres::HuberLoss(2.0))
              : std::unique_ptr<ceres::LossFunction>(new ceres::CauchyLoss(2.0));
    double previous = -std::numeric_limits<double>::infinity();
    for (const double r : {-40.0, -2.5, -1.9, -1e-5, 0.0, 1e-9, 1e-5, 0.3, 1.9, 2.0, 2.1, 40.0}) {
      double rho[3];
      loss->Evaluate(r * r, rho);
      const double f = edge(r);
      EXPECT_NEAR(f * f, rho[0], 1e-9 * std::max(1.0, rho[0])) << r << (huber ? " huber" : "");
      EXPECT_EQ(f < 0, r < 0) << r;
      EXPECT_GT(f, previous) << r;
      previous = f;
      const ceres::Jet<double, 1> jet = edge(ceres::Jet<double, 1>(r, 0));
      EXPECT_NEAR(jet.a * jet.v[0], rho[1] * r, 1e-9 * std::max(1.0, std::abs(r))) << r;
    }
    EXPECT_NEAR(edge(1e-5), 1e-5, 1e-15);
    // A large edge residual counts for far less than its square (Cauchy: 4 log(1 + 100)).
    EXPECT_LT(edge(20.0) * edge(20.0), 0.2 * 400.0);
  }
}

TEST(Residuals, DriftingCostsAndThePriorMatchNumericDerivatives) {
  const Probe probe;
  const Eigen::Isometry3d& world_from_body = probe.world_from_body;
  const ObservationModel& m = probe.m;
  ceres::EigenQuaternionManifold quaternion;
  const std::vector<const ceres::Manifold*> manifolds = {&quaternion, nullptr, nullptr, nullptr,
                                                         nullptr};
  ceres::NumericDiffOptions numeric;
  // The checker's Ridders steps start at 1 % of each parameter, across which the cuboid's
  // extreme corners change: start small.
  numeric.ridders_relative_initial_step_size = 1e-5;
  const Eigen::Quaterniond& q = probe.q;
  const Eigen::Vector3d& t = probe.t;
  const Eigen::Vector3d centre = world_from_body * Eigen::Vector3d(0.9, 0.1, 0.08);
  LandmarkVector landmark;
  landmark << centre.x(), centre.y(), centre.z(), 0.04, 0.025, 0.3;
  const Eigen::Vector3d knot_a(0.02, -0.01, 0.01), knot_b(-0.01, 0.03, -0.02);
  const DriftInterpolation drift{0.3, {0.1, -0.3}, {0.6, 0.2}};
  const double* parameters[5] = {q.coeffs().data(), t.data(), landmark.data(), knot_a.data(),
                                 knot_b.data()};
  for (ceres::CostFunction* cost :
       {makeDriftingCost(CentreResidual{m}, drift),
        makeDriftingCost(FloorContactResidual{m, 0.0}, drift),
        makeDriftingCost(TopEdgeResidual{m, 0.0, -1.0}, drift),
        makeDriftingCost(CuboidBoxResidual{m, {250, 350, 200, 300}, 0.0}, drift),
        makeDriftingCost(EdgeWise<CuboidBoxResidual>{{m, {250, 350, 200, 300}, 0.0}, {false, 2.0}},
                         drift)}) {
    std::unique_ptr<ceres::CostFunction> owned(cost);
    ceres::GradientChecker checker(owned.get(), &manifolds, numeric);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters, 1e-7, &results)) << results.error_log;
  }
  std::unique_ptr<ceres::CostFunction> prior(
      makeDriftPriorCost(DriftPrior{{0.1, -0.3}, {0.6, 0.2}, 0.05, 0.02}));
  const std::vector<const ceres::Manifold*> no_manifolds = {nullptr, nullptr};
  ceres::GradientChecker checker(prior.get(), &no_manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  const double* knots[2] = {knot_a.data(), knot_b.data()};
  EXPECT_TRUE(checker.Probe(knots, 1e-7, &results)) << results.error_log;
  std::unique_ptr<ceres::CostFunction> footprint(
      makeFootprintPriorCost(FootprintPrior{0.05, 0.05, 0.0, 0.5, 2.0}));
  const std::vector<const ceres::Manifold*> one_block = {nullptr};
  ceres::GradientChecker footprint_checker(footprint.get(), &one_block, numeric);
  const double* landmark_block[1] = {landmark.data()};
  EXPECT_TRUE(footprint_checker.Probe(landmark_block, 1e-7, &results)) << results.error_log;
}

TEST(Residuals, ADriftCorrectionSharedByBothKnotsIsOneRigidMotionAndCostsNoPrior) {
  const ObservationModel m = makeObservationModel(
      vacuum(),
      makeRigid(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())),
                {1.5, -0.4, 0.0}),
      {0, 0}, 1.0);
  // The same world motion, written about two anchors: rotation θ about the vertical through
  // the anchor, then the shift.
  const double theta = 0.05;
  const Eigen::Vector2d anchor_a(0.2, 0.1), anchor_b(2.0, -1.0), shift_a(0.03, -0.02);
  const Eigen::Rotation2Dd r(theta);
  const Eigen::Vector2d shift_b = anchor_a + r * (anchor_b - anchor_a) + shift_a - anchor_b;
  const Eigen::Vector3d knot_a(shift_a.x(), shift_a.y(), theta),
      knot_b(shift_b.x(), shift_b.y(), theta);
  const Eigen::Vector2d p = m.world_from_body_translation.head<2>();
  const Eigen::Vector2d expected = anchor_a + r * (p - anchor_a) + shift_a;
  for (const double alpha : {0.0, 0.35, 1.0}) {
    const BodyPose<double> pose = correctedPose(m, DriftInterpolation{alpha, anchor_a, anchor_b},
                                                knot_a.data(), knot_b.data());
    EXPECT_NEAR((pose.position.head<2>() - expected).norm(), 0.0, 1e-12) << alpha;
    EXPECT_NEAR(pose.position.z(), m.world_from_body_translation.z(), 1e-12);
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) * m.body_from_world_rotation.transpose();
    EXPECT_TRUE(pose.bodyFromWorld().isApprox(rotation.transpose(), 1e-12)) << alpha;
  }
  double residual[3];
  DriftPrior{anchor_a, anchor_b, 0.01, 0.001}(knot_a.data(), knot_b.data(), residual);
  for (const double r3 : residual) EXPECT_NEAR(r3, 0.0, 1e-12);
  // Zero corrections give back the logged pose.
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const BodyPose<double> logged =
      correctedPose(m, DriftInterpolation{0.5, anchor_a, anchor_b}, zero.data(), zero.data());
  EXPECT_TRUE(logged.position.isApprox(m.world_from_body_translation, 1e-12));
  EXPECT_TRUE(logged.bodyFromWorld().isApprox(m.body_from_world_rotation, 1e-12));
}

TEST(ExtrinsicRefiner, SparseAndDenseLinearAlgebraGiveTheSameEstimateAndSigma) {
  const Eigen::Isometry3d truth =
      perturbed(vacuum().body_from_camera, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 7, 0.5, 4.0, 0.06);
  const RefinementResult sparse = refine(s);
  RefinerOptions dense_options;
  dense_options.sparse_linear_algebra = false;
  const RefinementResult dense = refine(s, dense_options);
  ASSERT_TRUE(sparse.ok() && dense.ok()) << sparse.failure << dense.failure;
  ASSERT_TRUE(sparse.covariance_ok && dense.covariance_ok);
  // The same estimate to within a fifth of its 1σ on every axis (the cuboid's cost is
  // piecewise smooth: the two stop at slightly different points, and polish the footprints
  // differently), and the same 1σ.
  for (std::size_t axis = 0; axis < 6; ++axis) {
    ASSERT_TRUE(sparse.sigma_formal[axis] && dense.sigma_formal[axis]) << kAxisNames[axis];
    EXPECT_NEAR(*sparse.delta[axis], *dense.delta[axis], 0.2 * *dense.sigma_formal[axis])
        << kAxisNames[axis];
    EXPECT_NEAR(*sparse.sigma_formal[axis], *dense.sigma_formal[axis],
                0.02 * *dense.sigma_formal[axis])
        << kAxisNames[axis];
  }
}

TEST(ExtrinsicRefiner, TheDriftModelAbsorbsADriftingTrajectory) {
  const Eigen::Isometry3d nominal = vacuum().body_from_camera;
  const Eigen::Isometry3d truth = perturbed(nominal, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  // The logged poses turn 4° and slide 6 cm over the minute, so the second loop sees the
  // objects somewhere else than the first.
  const Scene s = makeScene(truth, false, 7, 0.5, 4.0, 0.06);
  const auto worst = [&](const RefinementResult& r) {
    const Eigen::Vector3d rotation = rotationDeltaBody(truth, r.refined).cwiseAbs() / kDeg;
    const Eigen::Vector3d translation = (r.refined.translation() - truth.translation()).cwiseAbs();
    return std::pair{rotation.maxCoeff(), translation.maxCoeff()};
  };
  RefinerOptions exact;
  exact.model_drift = false;
  const RefinementResult without = refine(s, exact);
  ASSERT_TRUE(without.ok()) << without.failure;
  const auto [rotation_without, translation_without] = worst(without);
  EXPECT_TRUE(rotation_without > 0.3 || translation_without > 0.015)
      << rotation_without << " deg, " << translation_without << " m";
  const RefinementResult with = refine(s);
  ASSERT_TRUE(with.ok()) << with.failure;
  EXPECT_EQ(with.drift_knots, 13u);  // 59.9 s at one knot per 5 s
  for (const bool h : with.held) EXPECT_FALSE(h);
  const auto [rotation_with, translation_with] = worst(with);
  EXPECT_LT(rotation_with, 0.2);
  EXPECT_LT(translation_with, 0.01);
  EXPECT_GT(with.max_drift_deg, 2.0);  // it found the drift
}

TEST(ExtrinsicRefiner, RecoversAPerturbedMountingOnEveryAxis) {
  const Eigen::Isometry3d nominal = vacuum().body_from_camera;
  // 1° roll, 2° pitch, 1.5° yaw, 3 cm forward.
  const Eigen::Isometry3d truth = perturbed(nominal, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 7);
  const RefinementResult r = refine(s);
  ASSERT_TRUE(r.ok()) << r.failure;
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.covariance_ok);
  for (const bool h : r.held) EXPECT_FALSE(h);
  const Eigen::Vector3d rotation_error = rotationDeltaBody(truth, r.refined) / kDeg;
  const Eigen::Vector3d translation_error = r.refined.translation() - truth.translation();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(rotation_error(i)), 0.2) << kAxisNames[i];
    EXPECT_LT(std::abs(translation_error(i)), 0.01) << kAxisNames[3 + i];
    ASSERT_TRUE(r.sigma[i] && r.sigma[3 + i]);
    EXPECT_GT(*r.sigma[i], 0.0);
  }
  EXPECT_NEAR(*r.delta[1], 2.0, 0.2);    // pitch, degrees
  EXPECT_NEAR(*r.delta[3], 0.03, 0.01);  // x, metres
  EXPECT_GT(r.rms_before_px, 3.0 * r.rms_after_px);
  EXPECT_LT(r.rms_after_px, 1.5);
}

TEST(ExtrinsicRefiner, TheCylinderModelRecoversAMountingFromItsOwnBoxes) {
  const Eigen::Isometry3d truth =
      perturbed(vacuum().body_from_camera, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 7, 0.5, 0.0, 0.0, Shape::kPointFootprint);
  RefinerOptions o;
  o.box_model = BoxModel::kCylinder;
  // Every view agrees with its object here; verification at its gate would also take out the
  // noise's tail (about a tenth of the views), which this scene's aim is not set for.
  o.verify_gate = 0.0;
  const RefinementResult r = refine(s, o);
  ASSERT_TRUE(r.ok()) << r.failure;
  EXPECT_TRUE(r.covariance_ok);
  EXPECT_EQ(r.residual_blocks, 2 * r.observations);  // top edge and floor contact
  const Eigen::Vector3d rotation_error = rotationDeltaBody(truth, r.refined) / kDeg;
  const Eigen::Vector3d translation_error = r.refined.translation() - truth.translation();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(rotation_error(i)), 0.2) << kAxisNames[i];
    EXPECT_LT(std::abs(translation_error(i)), 0.01) << kAxisNames[3 + i];
  }
}

TEST(ExtrinsicRefiner, CuboidBoxesReadAsCylindersBiasTheEstimate) {
  // Boxes of cuboids seen obliquely: the cuboid model recovers the mounting, the cylinder
  // model (box middle column = the centre's, bottom = a contact r nearer) is pulled off.
  const Eigen::Isometry3d truth =
      perturbed(vacuum().body_from_camera, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 11, 0.0);
  const auto worst = [&](const RefinementResult& r) { return worstOfAim(truth, r); };
  const RefinementResult cuboid = refine(s);
  RefinerOptions o;
  o.box_model = BoxModel::kCylinder;
  const RefinementResult cylinder = refine(s, o);
  ASSERT_TRUE(cuboid.ok() && cylinder.ok()) << cuboid.failure << cylinder.failure;
  EXPECT_EQ(cuboid.residual_blocks, cuboid.observations);         // one 4-edge box each
  EXPECT_LT(worst(cuboid), 0.1) << cuboid.rms_after_px << " px";  // within 0.02° and 1 mm
  EXPECT_GT(worst(cylinder), 3.0 * worst(cuboid));
  EXPECT_LT(cuboid.rms_after_px, 0.5);
  EXPECT_GT(cylinder.rms_after_px, 2.0 * cuboid.rms_after_px);
}

TEST(ExtrinsicRefiner, AnOccludedEdgeCountsLessThanItsWholeBox) {
  // A third of the boxes have one edge moved in by an occluder. The loss applied to each edge
  // discounts that edge alone; applied to the whole box it must discount the box or follow it.
  const Eigen::Isometry3d truth =
      perturbed(vacuum().body_from_camera, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 7, 0.5, 0.0, 0.0, Shape::kCuboid, 0.33);
  const auto worst = [&](const RefinementResult& r) { return worstOfAim(truth, r); };
  const RefinementResult edge_wise = refine(s);
  RefinerOptions o;
  o.edge_wise_loss = false;
  const RefinementResult whole_box = refine(s, o);
  ASSERT_TRUE(edge_wise.ok() && whole_box.ok()) << edge_wise.failure << whole_box.failure;
  EXPECT_TRUE(edge_wise.covariance_ok);
  EXPECT_LT(worst(edge_wise), 1.0) << worst(whole_box);  // within 0.2° and 1 cm
  EXPECT_GT(worst(whole_box), 1.3 * worst(edge_wise));
}

TEST(ExtrinsicRefiner, ViewsPredictedAtTheBorderAreLeftOut) {
  // Objects cut by the image border are boxed at the border, then every edge gets 2 px of
  // noise: a cut edge that moved inwards past border_px passes the observed-box test, and an
  // edge just inside the border is kept only when its noise moved it inwards.
  const Eigen::Isometry3d truth =
      perturbed(vacuum().body_from_camera, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 7, 2.0, 0.0, 0.0, Shape::kCuboid, 0.0, true);
  const auto worst = [&](const RefinementResult& r) { return worstOfAim(truth, r); };
  const RefinementResult dropped = refine(s, {}, 2.0);
  RefinerOptions o;
  o.drop_predicted_truncated = false;
  const RefinementResult kept = refine(s, o, 2.0);
  ASSERT_TRUE(dropped.ok() && kept.ok()) << dropped.failure << kept.failure;
  EXPECT_LT(dropped.observations, kept.observations);
  EXPECT_GT(dropped.near_border_views, 0u);
  EXPECT_EQ(kept.near_border_views, 0u);
  EXPECT_LT(worst(dropped), 1.0) << worst(kept);  // within 0.2° and 1 cm
  EXPECT_GT(worst(kept), 1.5 * worst(dropped));
}

TEST(ExtrinsicRefiner, StartsFromAGivenEstimateAndReportsAboutTheNominal) {
  const Eigen::Isometry3d nominal = vacuum().body_from_camera;
  const Eigen::Isometry3d truth = perturbed(nominal, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 7);
  RefinerOptions o;
  o.sigma_box_fraction = 0.0;
  o.sigma_px = 0.5;
  o.guided_rounds = 0;  // the same associations, so the same problem from either start
  const std::vector<Associations> a = {{&s.episode, s.group}};
  const RefinementResult from_nominal = refineExtrinsic(a, o);
  // Started 0.3° and 5 mm off the truth on every axis.
  const RefinementResult from_near =
      refineExtrinsic(a, o, perturbed(truth, {0.3, -0.3, 0.3}, {0.005, -0.005, 0.005}));
  ASSERT_TRUE(from_nominal.ok() && from_near.ok());
  EXPECT_TRUE(from_near.nominal.isApprox(nominal, 1e-12));
  // The RMS before is the nominal's (landmarks triangulated at the start fit it a little
  // differently).
  EXPECT_NEAR(from_near.rms_before_px, from_nominal.rms_before_px,
              0.05 * from_nominal.rms_before_px);
  // Nearly the same minimum (the cuboid's cost is piecewise smooth — its extreme corners
  // change — and its footprints have modes: two starts stop within a fraction of the 1σ),
  // and deltas about the nominal, not the start.
  EXPECT_LT(rotationDeltaBody(from_nominal.refined, from_near.refined).norm() / kDeg, 0.05);
  EXPECT_LT((from_nominal.refined.translation() - from_near.refined.translation()).norm(), 1e-3);
  EXPECT_NEAR(*from_near.delta[1], 2.0, 0.2);    // pitch, degrees
  EXPECT_NEAR(*from_near.delta[3], 0.03, 0.01);  // x, metres
}

TEST(ExtrinsicRefiner, AStraightDriveHoldsTheAxesItCannotSee) {
  const Eigen::Isometry3d nominal = vacuum().body_from_camera;
  const Scene s = makeScene(perturbed(nominal, {0, 1.0, 0}, {0, 0, 0}), true, 3);
  const RefinementResult r = refine(s);
  ASSERT_TRUE(r.ok()) << r.failure;
  // Driving straight along body x, the mounting's x offset is indistinguishable from moving
  // every landmark along the track.
  EXPECT_TRUE(r.held[3]) << "x";
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(r.held[i], !r.delta[i].has_value()) << kAxisNames[i];
    EXPECT_EQ(r.held[i], !r.sigma[i].has_value()) << kAxisNames[i];
  }
  // Held axes stay at their nominal values.
  EXPECT_NEAR(r.refined.translation().x(), nominal.translation().x(), 1e-12);
}

TEST(ExtrinsicRefiner, AStraightDriveMakesTheCheckInconclusiveOnTheUnseenAxes) {
  // A correctly mounted camera driven straight: nothing fails, but x cannot be seen, so the
  // verdict is INCONCLUSIVE naming it rather than PASS.
  const Scene s = makeScene(vacuum().body_from_camera, true, 4);
  const RefinementResult r = refine(s);
  ASSERT_TRUE(r.ok()) << r.failure;
  const CheckResult c = checkCalibration(r, {});
  EXPECT_EQ(c.verdict, Verdict::kInconclusive) << c.reason;
  EXPECT_TRUE(c.failed_axes.empty()) << c.reason;
  EXPECT_NE(std::find(c.undetermined_axes.begin(), c.undetermined_axes.end(), "x"),
            c.undetermined_axes.end());
  EXPECT_EQ(c.axes[3], AxisStatus::kUnobservable);
}

TEST(ExtrinsicRefiner, WithoutTheFloorResidualTheHeightIsUnobservable) {
  const Scene s = makeScene(vacuum().body_from_camera, false, 5);
  RefinerOptions o;
  o.floor_residual = false;
  const RefinementResult r = refine(s, o);
  ASSERT_TRUE(r.ok()) << r.failure;
  EXPECT_TRUE(r.held[5]) << "z";
  EXPECT_FALSE(r.delta[5].has_value());
  EXPECT_FALSE(refine(s).held[5]);  // with it, the height is estimated
}

TEST(ExtrinsicRefiner, TheJackknifeGivesEachLandmarksPullAndTheSpreadOfThem) {
  const Eigen::Isometry3d truth =
      perturbed(vacuum().body_from_camera, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  const Scene s = makeScene(truth, false, 7);
  RefinerOptions o;
  o.guided_rounds = 0;  // the landmarks are the given groups
  const RefinementResult r = refine(s, o, 0.5, true);
  ASSERT_TRUE(r.ok()) << r.failure;
  ASSERT_EQ(r.landmark_reports.size(), r.landmarks);
  std::size_t views = 0;
  for (const LandmarkReport& l : r.landmark_reports) {
    views += l.detections.size();
    EXPECT_EQ(l.episode_id, "e");
    EXPECT_LT(l.rms_px, 3.0);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_TRUE(l.pull[i].has_value()) << kAxisNames[i];
  }
  EXPECT_EQ(views, r.observations);
  const auto n = static_cast<double>(r.landmarks);
  for (std::size_t i = 0; i < 6; ++i) {
    // The estimate without landmark l is δ − pull(l): their spread is the jackknife's σ.
    double mean = 0.0, squares = 0.0;
    for (const LandmarkReport& l : r.landmark_reports) mean += *l.pull[i] / n;
    for (const LandmarkReport& l : r.landmark_reports) {
      squares += (*l.pull[i] - mean) * (*l.pull[i] - mean);
    }
    ASSERT_TRUE(r.sigma_jackknife[i] && r.sigma_formal[i] && r.sigma[i]) << kAxisNames[i];
    EXPECT_NEAR(*r.sigma_jackknife[i], std::sqrt((n - 1) / n * squares),
                1e-6 * *r.sigma_jackknife[i])
        << kAxisNames[i];
    // The σ the check uses: the larger of the two, with the model term in quadrature.
    const double model = i < 3 ? o.model_sigma_deg : o.model_sigma_m;
    EXPECT_NEAR(*r.sigma[i], std::hypot(std::max(*r.sigma_formal[i], *r.sigma_jackknife[i]), model),
                1e-8 * *r.sigma[i])
        << kAxisNames[i];
  }
  // A pull is the estimate less the estimate without that landmark: refined again with the
  // first landmark's detections left out (and no verification, so that the views are the same
  // but for those), the estimate moves by its pull.
  o.verify_gate = 0.0;
  const RefinementResult all = refine(s, o, 0.5, true);
  ASSERT_TRUE(all.ok()) << all.failure;
  Scene without = s;
  const std::size_t first_group =
      s.group[static_cast<std::size_t>(all.landmark_reports.front().detections.front().value())];
  for (std::size_t d = 0; d < without.group.size(); ++d) {
    if (without.group[d] == first_group) without.group[d] = 1000 + d;  // a group of one
  }
  const RefinementResult rest = refine(without, o);
  ASSERT_TRUE(rest.ok()) << rest.failure;
  EXPECT_EQ(rest.landmarks + 1, all.landmarks);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(*all.delta[i] - *rest.delta[i], *all.landmark_reports.front().pull[i],
                0.2 * *all.sigma_formal[i])
        << kAxisNames[i];
  }
}

// The boxes of `objects` moved by independent noise of `noise_px` on each edge: each such
// landmark's views disagree with one another (an object that moved, boxes of two objects).
Scene withDisagreeingViews(const Scene& s, const std::vector<std::int64_t>& objects,
                           double noise_px) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, noise_px);
  std::vector<Detection> dets = s.episode.detections();
  for (Detection& d : dets) {
    if (std::find(objects.begin(), objects.end(), d.object_id->value()) == objects.end()) continue;
    const double dx = n(rng), dy = n(rng);
    d.box_px = {d.box_px.x_min + dx, d.box_px.y_min + dy, d.box_px.x_max + dx, d.box_px.y_max + dy};
  }
  Scene out = s;
  out.episode = Episode(s.episode.id(), s.episode.camera(), s.episode.frames(), dets);
  return out;
}

// The objects of the first `count` landmarks of a refinement of `s`.
std::vector<std::int64_t> landmarkObjects(const Scene& s, std::size_t count) {
  RefinerOptions o;
  o.guided_rounds = 0;
  const RefinementResult r = refine(s, o);
  std::vector<std::int64_t> objects;
  for (std::size_t l = 0; l < count && l < r.landmark_reports.size(); ++l) {
    const DetectionId d = r.landmark_reports[l].detections.front();
    objects.push_back(
        s.episode.detections()[static_cast<std::size_t>(d.value())].object_id->value());
  }
  return objects;
}

TEST(ExtrinsicRefiner, VerificationDropsALandmarkWhoseViewsDisagree) {
  const Eigen::Isometry3d nominal = vacuum().body_from_camera;
  // Two landmarks' objects boxed 25 px off at random in every view (the test's σ is 0.5 px).
  const Scene scene = makeScene(nominal, false, 9);
  const std::vector<std::int64_t> moved = landmarkObjects(scene, 2);
  ASSERT_EQ(moved.size(), 2u);
  const Scene s = withDisagreeingViews(scene, moved, 25.0);
  RefinerOptions o;
  o.guided_rounds = 0;  // guided matching would regroup the views
  RefinerOptions off = o;
  off.verify_gate = 0.0;
  const RefinementResult kept_in = refine(s, off);
  const RefinementResult r = refine(s, o);
  ASSERT_TRUE(r.ok() && kept_in.ok()) << r.failure << kept_in.failure;
  EXPECT_EQ(r.landmarks + 2, kept_in.landmarks);
  EXPECT_EQ(kept_in.disagreeing_views, 0u);
  EXPECT_GT(r.disagreeing_views, 0u);
  for (const LandmarkReport& l : r.landmark_reports) {
    for (const DetectionId d : l.detections) {
      const std::int64_t object =
          s.episode.detections()[static_cast<std::size_t>(d.value())].object_id->value();
      EXPECT_EQ(std::count(moved.begin(), moved.end(), object), 0);
    }
  }
  EXPECT_LT(worstOfAim(nominal, r), 1.0);
  EXPECT_NE(checkCalibration(r, CheckOptions{}).verdict, Verdict::kFail);
}

TEST(ExtrinsicRefiner, TooFewLandmarksLeftByVerificationIsInconclusive) {
  const Scene scene = makeScene(vacuum().body_from_camera, false, 9);
  const Scene s = withDisagreeingViews(scene, landmarkObjects(scene, 1), 25.0);
  RefinerOptions o;
  o.guided_rounds = 0;
  RefinerOptions off = o;
  off.verify_gate = 0.0;
  const RefinementResult kept_in = refine(s, off);
  ASSERT_TRUE(kept_in.ok()) << kept_in.failure;
  o.min_landmarks = static_cast<int>(kept_in.landmarks);  // every one must agree
  const RefinementResult r = refine(s, o);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.failure.find("agree"), std::string::npos) << r.failure;
  EXPECT_EQ(checkCalibration(r, CheckOptions{}).verdict, Verdict::kInconclusive);
}

TEST(ExtrinsicRefiner, TheSigmaCoversTheErrorOnSimulatedSessions) {
  // Every axis of a bumped mounting on noisy scenes of several seeds, drifting and not: at
  // least 90 % of the estimates lie within 2σ of the truth.
  const Eigen::Isometry3d truth =
      perturbed(vacuum().body_from_camera, {1.0, 2.0, 1.5}, {0.03, 0, 0});
  int covered = 0, estimates = 0;
  for (const std::uint32_t seed : {11u, 12u, 13u, 14u}) {
    const Scene s = makeScene(truth, false, seed, 1.0, seed % 2 == 0 ? 3.0 : 0.0, 0.04);
    const RefinementResult r = refine(s, {}, 1.0, true);
    ASSERT_TRUE(r.ok()) << r.failure;
    const Eigen::Vector3d rotation = rotationDeltaBody(truth, r.refined) / kDeg;
    const Eigen::Vector3d translation = r.refined.translation() - truth.translation();
    for (std::size_t i = 0; i < 6; ++i) {
      ASSERT_TRUE(r.sigma[i]) << kAxisNames[i];
      const double error = i < 3 ? rotation(static_cast<Eigen::Index>(i))
                                 : translation(static_cast<Eigen::Index>(i - 3));
      ++estimates;
      covered += std::abs(error) <= 2.0 * *r.sigma[i];
    }
  }
  EXPECT_GE(covered, 0.9 * estimates) << covered << " of " << estimates;
}

TEST(ExtrinsicRefiner, TooFewObjectsIsAnAnswerNotAnEstimate) {
  Scene s = makeScene(vacuum().body_from_camera, false, 9);
  // Every detection its own group: no landmark has three views.
  for (std::size_t i = 0; i < s.group.size(); ++i) s.group[i] = i;
  const RefinementResult r = refine(s);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.failure.find("too few objects"), std::string::npos) << r.failure;
  for (const auto& d : r.delta) EXPECT_FALSE(d.has_value());
}

TEST(RefinerOptions, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(RefinerOptions().validate());
  const auto rejects = [](auto change, const std::string& field) {
    RefinerOptions o;
    change(o);
    try {
      o.validate();
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  rejects([](RefinerOptions& o) { o.sigma_px = 0; }, "sigma_px");
  rejects([](RefinerOptions& o) { o.loss_scale = -1; }, "loss_scale");
  rejects([](RefinerOptions& o) { o.min_observations = 1; }, "min_observations");
  rejects([](RefinerOptions& o) { o.min_landmarks = 0; }, "min_landmarks");
  rejects([](RefinerOptions& o) { o.max_observable_sigma_deg = 0; }, "max_observable_sigma_deg");
  rejects([](RefinerOptions& o) { o.floor_z_m = NAN; }, "floor_z_m");
  rejects([](RefinerOptions& o) { o.drift_knot_interval_s = 0; }, "drift_knot_interval_s");
  rejects([](RefinerOptions& o) { o.drift_position_fraction = -0.1; }, "drift_position_fraction");
  rejects([](RefinerOptions& o) { o.drift_heading_deg_per_m = NAN; }, "drift_heading_deg_per_m");
  rejects([](RefinerOptions& o) { o.drift_turn_fraction = 0; }, "drift_turn_fraction");
  rejects([](RefinerOptions& o) { o.guided_rounds = -1; }, "guided_rounds");
  rejects([](RefinerOptions& o) { o.guided_gate = 0; }, "guided_gate");
  rejects([](RefinerOptions& o) { o.predicted_border_sigmas = -1; }, "predicted_border_sigmas");
  rejects([](RefinerOptions& o) { o.verify_gate = -1; }, "verify_gate");
  rejects([](RefinerOptions& o) { o.model_sigma_deg = NAN; }, "model_sigma_deg");
  rejects([](RefinerOptions& o) { o.model_sigma_m = -0.01; }, "model_sigma_m");
}

}  // namespace
}  // namespace voxmatch::calib
