#pragma once
// Refinement of the camera's mounting extrinsic (body_from_camera) from the cross-view
// consistency of associated detections, with Ceres.
//
// Each group of associated detections (a static object, e.g. a group of mined positives) gets
// one landmark — a centre, initialised by triangulating its detections' box-centre rays, and a
// footprint. Residuals, whitened by a per-detection σ that grows with the box's size:
//  - (floor robots, on by default) the object rests on the floor, which makes the camera's
//    height observable. With the cuboid model (the default) it is an upright cuboid — half
//    extents a, b ∈ [0, max_footprint_radius_m] (5 cm to start), a heading ψ and a height —
//    whose box is the bounding box of its 8 corners' projections: its x_min, x_max, y_min and
//    y_max are the residuals. A weak prior on the footprint (σ = max_footprint_radius_m and
//    2 rad) keeps a side that no box sees from leaving a free direction; the first fit of the
//    landmarks starts from three headings, and after the solve each landmark is fitted again
//    from three headings at the estimate (a footprint can stay in a mode the early estimates
//    favoured), the whole problem solved again when one improves. With the cylinder model the box
//    spans the object from its top edge to its nearest floor contact: the contact — the centre's
//    floor point (x, y, floor_z) moved a footprint radius r towards the camera — projects to the
//    box's bottom centre and the top edge — at 2 z − floor_z, r nearer when the camera is
//    below it, r farther when above — to the box's top centre (why: docs/calibration.md).
//  - without the floor residual: the landmark's centre projects to the box centre.
// Boxes touching the image border (truncated) are left out, and (cuboid model) guided matching
// leaves out views whose predicted box nears a border. A robust loss (Cauchy or Huber,
// scale in whitened units) limits wrong associations; with the cuboid model it applies to each
// box edge on its own (edge_wise_loss), so an occluded side costs only its edge. Robot poses are
// constants, corrected (option, on by default) by a smooth planar drift model with a prior; guided
// matching (on by default) associates every detection that matches a landmark after a first solve.
// The linear solver is Schur-type with the landmarks eliminated (sparse when Ceres has
// SuiteSparse).
//
// Axes. Rotation deltas are about the body axes (roll about x forward, pitch about y left, yaw
// about z up), translation deltas along them. A robot on a floor moves in a plane, so some
// axes may be unobservable (the camera height without the floor residual; roll on a
// straight-line drive): after a first solve the marginal σ of each axis is computed from the
// reduced (landmarks eliminated) information matrix; axes above the observability limits are
// held at their nominal values (a subset manifold) and the problem is solved again. No value
// is reported for a held axis. The final uncertainty comes from ceres::Covariance in the
// tangent space.

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "voxmatch/core/episode.hpp"
#include "voxmatch/core/image_border.hpp"
#include "voxmatch/io/option_schema.hpp"

namespace voxmatch::calib {

enum class Loss { kCauchy, kHuber };

/// How an object on the floor fills its box (with the floor residual).
enum class BoxModel {
  /// An upright cuboid (half extents a, b, heading ψ, height): its box is the bounding box of
  /// its corners' projections, and all four box edges are residuals.
  kCuboid,
  /// A vertical body of footprint radius r: the box's bottom centre is the floor contact r
  /// nearer the camera, its top centre the top edge (the box width is not used).
  kCylinder,
};

struct RefinerOptions {
  bool floor_residual = true;
  /// With the floor residual: the object model its box is read with (BoxModel).
  BoxModel box_model = BoxModel::kCuboid;
  double floor_z_m = 0.0;
  /// As the miners' option: the floor seen from frame i lies at z(world_from_body(i)) +
  /// floor_z_m (road data), and each floor-contact residual uses its own frame's floor.
  bool floor_below_body = false;
  /// Upper bound of a landmark's footprint half extents (cuboid) or radius (cylinder): 0.5 m
  /// for household objects, a few metres for cars.
  double max_footprint_radius_m = 0.5;
  /// σ of each observed box point or edge: sigma_px + sigma_box_fraction × the box
  /// diagonal (the visible part of an object moves its box centre more in a larger box).
  double sigma_px = 1.0;
  double sigma_box_fraction = 0.05;
  Loss loss = Loss::kCauchy;
  double loss_scale = 2.0;  ///< in whitened units
  /// With the cuboid model: the loss applies to each of a box's four edges on its own rather
  /// than to the box as a whole. An occluder (furniture, another object) moves one or two
  /// edges of a box inwards; the others still locate the object (docs/calibration.md).
  bool edge_wise_loss = true;
  double border_px = kImageBorderPx;  ///< a box within this of a border is cut (image_border.hpp)
  int min_observations = 3;           ///< usable detections (distinct frames) a landmark needs
  int min_landmarks = 3;              ///< below this the refinement gives up (too few objects)
  double min_baseline_m = 0.05;       ///< spread of camera centres a landmark's views need
  /// An axis whose marginal 1σ exceeds these (with every other free axis estimated jointly)
  /// is unobservable and held at its nominal value.
  double max_observable_sigma_deg = 1.0;
  double max_observable_sigma_m = 0.05;
  int max_iterations = 100;

  /// Drift model. A logged trajectory (VSLAM, odometry) drifts between revisits of an
  /// object; taken as exact, that drift lands in the extrinsic. With the model, each episode's
  /// trajectory gets a knot every drift_knot_interval_s carrying a planar correction —
  /// rotation θ about the vertical through the robot's logged position there and a
  /// horizontal shift, a rigid motion of the world — interpolated linearly between knots and
  /// applied to the logged poses, which stay constants. The first knot of each episode is
  /// held at zero (the gauge: a correction shared by all knots is a motion of the whole
  /// world). A prior ties consecutive knots: 1σ of the change = drift_position_fraction ×
  /// the distance travelled between them (+1 mm) in position, and drift_heading_deg_per_m ×
  /// the distance + drift_turn_fraction × the angle turned (+0.01°) in heading — what a
  /// VSLAM or odometry drifts by.
  bool model_drift = true;
  double drift_knot_interval_s = 5.0;
  double drift_position_fraction = 0.02;
  double drift_heading_deg_per_m = 1.0;
  double drift_turn_fraction = 0.01;

  /// Guided matching, guided_rounds times after the first solve: every untruncated detection
  /// whose box matches a landmark's prediction in its frame (its residuals above, within
  /// guided_gate in whitened RMS; each detection
  /// and each landmark taking its best match in a frame) is associated with that landmark,
  /// and the problem is rebuilt from those groups and solved again. The given associations
  /// then only seed the landmarks, so that views beyond the miner's reach, and views the
  /// logged extrinsic placed wrongly, count too.
  int guided_rounds = 1;
  double guided_gate = 2.0;
  /// With the cuboid model, guided matching also leaves out a view whose *predicted* box (at
  /// the first solve) comes within border_px + predicted_border_sigmas × its σ of an image
  /// border. The observed-box test alone keeps a truncated view whenever the detector's
  /// noise moved its cut edge inwards past border_px, and drops a view whose edge lies just
  /// inside the border whenever the noise moved it outwards, so that the views kept depend on
  /// the noise of the boxes judged.
  bool drop_predicted_truncated = true;
  double predicted_border_sigmas = 2.0;  ///< the margin beyond border_px, in the view's σ
  /// Sparse linear algebra (SuiteSparse): SPARSE_SCHUR for the solves and SPARSE_QR for the
  /// covariance, instead of DENSE_SCHUR and DENSE_SVD. The drift knots stay in the reduced
  /// system once the landmarks are eliminated, so its dense form grows with the cube of the
  /// knots. Same estimate within a fraction of its 1σ (the two stop at slightly different points of
  /// the cuboid model's piecewise-smooth cost). Ignored (dense) when Ceres was built without
  /// SuiteSparse.
  bool sparse_linear_algebra = true;

  /// Verification of each landmark's members after the solve (and guided matching): a view
  /// whose whitened RMS at the estimate exceeds verify_gate (per image point) leaves its
  /// landmark; a landmark left with fewer than min_observations views, or with fewer than half
  /// of its views, goes — its members disagree (two objects joined, an object that moved) — and
  /// the problem is solved again without them (at most three passes). 0 turns it off.
  double verify_gate = 2.0;
  /// Leave-one-out over the landmarks after the final solve: the problem solved again without
  /// each landmark (same held axes) gives its pull on every axis
  /// (RefinementResult::landmark_reports), and the spread of those estimates the jackknife 1σ.
  /// The covariance's 1σ covers the boxes' noise under the model; the jackknife's also what
  /// moves the estimate from one object to the next (a wrong association, an object the model
  /// fits worse). Costs one solve per landmark, in parallel.
  bool jackknife = true;
  /// A model-error term added in quadrature to every rotation axis's (and translation axis's)
  /// 1σ: what biases every landmark alike — a box centre that is not the projection of the
  /// object's centre, a heading bias of the logged poses — neither the covariance nor the
  /// jackknife sees, since it does not vary from one object to the next.
  double model_sigma_deg = 0.1;
  double model_sigma_m = 0.0;
  /// Threads for the leave-one-out solves (0: every core). Not an option of the schema:
  /// `calibrate` sets it from its --threads. Any value gives the same result.
  int threads = 0;

  /// Throws OptionError naming the field outside its range in refinerOptionSchema()
  /// (max_footprint_radius_m in (0, 10] m, σ, scales, gates and drift priors positive,
  /// sigma_box_fraction, border_px, min_baseline_m, predicted_border_sigmas, verify_gate,
  /// model_sigma_deg and model_sigma_m ≥ 0,
  /// min_observations ≥ 2, min_landmarks ≥ 1, max_iterations ≥ 1, guided_rounds ≥ 0,
  /// floor_z_m finite).
  void validate() const;
  /// Whether the loss applies to each box edge: the cuboid model, with the floor residual,
  /// and edge_wise_loss.
  [[nodiscard]] bool lossPerEdge() const {
    return floor_residual && box_model == BoxModel::kCuboid && edge_wise_loss;
  }
};

/// The voxel miner's min_score for the associations a calibration uses (mining's default is
/// 0.3): the refinement wants few, clean objects, and a group that joins two objects pulls
/// the estimate. `voxmatch calibrate` mines with it unless a config sets its own.
inline constexpr double kAssociationMinScore = 0.7;

/// Every option of RefinerOptions: key, flag, unit, range, doc (io/option_schema.hpp).
[[nodiscard]] const io::OptionSchema<RefinerOptions>& refinerOptionSchema();

/// The axes, in report order.
inline constexpr std::array<const char*, 6> kAxisNames = {"roll", "pitch", "yaw", "x", "y", "z"};

/// A value per axis (roll, pitch, yaw in degrees; x, y, z in metres); std::nullopt for a held
/// axis (or one that has none).
using AxisValues = std::array<std::optional<double>, 6>;

/// One landmark (an object) of the refinement, for a user to see which objects drive an
/// estimate.
struct LandmarkReport {
  std::size_t episode = 0;              ///< index into the associations given
  std::string episode_id;               ///< that episode's id
  std::vector<DetectionId> detections;  ///< its views, in the order of the episode's detections
  Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();  ///< refined centre, world frame
  double rms_px = 0.0;  ///< RMS pixel error of its residuals at the estimate
  /// The estimate less the estimate without this landmark (RefinerOptions::jackknife), on each
  /// axis not held; empty values without the jackknife.
  AxisValues pull;
};

struct RefinementResult {
  Eigen::Isometry3d nominal = Eigen::Isometry3d::Identity();  ///< body_from_camera given
  Eigen::Isometry3d refined = Eigen::Isometry3d::Identity();  ///< estimate (held axes nominal)
  /// Per axis (roll, pitch, yaw in degrees about the body axes; x, y, z in metres along them):
  /// the estimate less the nominal; std::nullopt for a held axis.
  AxisValues delta;
  /// The 1σ the check uses: the larger of sigma_formal and sigma_jackknife (either alone when
  /// the other is missing), with the model-error term (RefinerOptions::model_sigma_deg,
  /// model_sigma_m) added in quadrature. Every σ to 9 significant digits, so that it does not
  /// carry the linear algebra's rounding.
  AxisValues sigma;
  AxisValues sigma_formal;     ///< from the covariance (ceres::Covariance) at the estimate
  AxisValues sigma_jackknife;  ///< from the leave-one-out estimates (RefinerOptions::jackknife)
  /// Every landmark of the final solve, in the order of the associations' episodes and groups.
  std::vector<LandmarkReport> landmark_reports;
  std::array<bool, 6> held{};
  std::size_t landmarks = 0;
  std::size_t observations = 0;  ///< detections used
  /// Residual blocks: one per observation (cuboid box, or box centre without the floor
  /// residual), two with the cylinder model (top edge, floor contact).
  std::size_t residual_blocks = 0;
  /// RMS pixel error of the residuals used, per image point (two box edges count as one),
  /// nominal extrinsic
  double rms_before_px = 0.0;
  double rms_after_px = 0.0;  ///< … refined
  int iterations = 0;
  int guided_rounds = 0;  ///< guided-matching rounds that rebuilt the problem
  /// Views guided matching left out in its last round because their predicted box nears an
  /// image border (RefinerOptions::drop_predicted_truncated), though they matched a landmark.
  std::size_t near_border_views = 0;
  /// Views verification took out of their landmarks, those of the landmarks it dropped
  /// included (RefinerOptions::verify_gate).
  std::size_t disagreeing_views = 0;
  std::size_t drift_knots = 0;  ///< trajectory knots of the drift model (0 without it)
  double max_drift_m = 0.0;     ///< largest drift correction at a knot: shift (m) …
  double max_drift_deg = 0.0;   ///< … and heading (degrees)
  bool converged = false;
  bool covariance_ok = false;
  /// Why there is no estimate (too few landmarks, no usable detections); empty when there is.
  std::string failure;
  [[nodiscard]] bool ok() const { return failure.empty(); }
};

/// One episode's detections and their association: group[d] is the group of
/// episode.detections()[d] (as from mining::groupDetections).
struct Associations {
  const Episode* episode = nullptr;
  std::vector<std::size_t> group;
};

/// Refines the shared body_from_camera of every episode (they must share one camera; the
/// first episode's is the nominal) from the associations. The solve starts from `start` (an
/// earlier estimate: the alternation's previous round) or, without it, from the nominal; the
/// landmarks are triangulated there. Deltas, held axes and the RMS before are always about
/// the nominal. Validates the options; throws std::invalid_argument when an association's
/// group list does not match its episode. Never throws for too little data: the result says
/// why in `failure`.
[[nodiscard]] RefinementResult refineExtrinsic(
    std::span<const Associations> associations, const RefinerOptions& options,
    const std::optional<Eigen::Isometry3d>& start = std::nullopt);

/// Rotation delta of `estimate` from `nominal` as roll, pitch, yaw about the body axes (rad):
/// the rotation vector of R_estimate R_nominalᵀ.
[[nodiscard]] Eigen::Vector3d rotationDeltaBody(const Eigen::Isometry3d& nominal,
                                                const Eigen::Isometry3d& estimate);

}  // namespace voxmatch::calib
