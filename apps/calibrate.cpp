// voxmatch calibrate DATASET [--out camera.yaml] [--check] [--json]: refines the camera's
// mounting extrinsic from mined associations (alternating mining and refinement) and, with
// --check, gives a verdict on the logged calibration.

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <unistd.h>

#include "commands.hpp"
#include "option_flags.hpp"
#include "voxmatch/calib/check.hpp"
#include "voxmatch/calib/extrinsic_refiner.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/miner.hpp"
#include "voxmatch/mining/mining_options.hpp"
#include "voxmatch/mining/pair_set.hpp"

namespace voxmatch::cli {
namespace {

inline constexpr int kExitCheckFail = 3;
inline constexpr int kExitInconclusive = 4;

struct CalibrateArgs {
  std::string dataset;
  std::optional<std::filesystem::path> out;
  std::optional<std::filesystem::path> config;
  OptionFlags mining;  ///< --method, --max-depth, --floor-z: override the config's
  bool check = false;
  bool json = false;
  bool no_floor_residual = false;
  bool no_drift_model = false;
  bool whole_box_loss = false;
  bool keep_predicted_truncated = false;
  std::optional<double> drift_interval;
  std::optional<double> drift_position_fraction;
  std::optional<double> drift_heading_deg_per_m;
  int guided_rounds = 1;
  std::string loss = "cauchy";
  std::optional<double> loss_scale;
  std::string box_model = "cuboid";
  std::optional<double> max_footprint_radius;
  int rounds = 3;
  calib::CheckOptions tolerances;
  double tolerance_cm = 2.0;
  std::string axes = "roll,pitch,yaw,x,y,z";
  int threads = 0;
  bool force = false;
  io::ReadOptions read;
};

// The episodes with another body_from_camera.
std::vector<Episode> withMounting(const std::vector<Episode>& episodes,
                                  const Eigen::Isometry3d& body_from_camera) {
  std::vector<Episode> out;
  out.reserve(episodes.size());
  for (const Episode& e : episodes) {
    Camera c = e.camera();
    c.body_from_camera = body_from_camera;
    out.emplace_back(e.id(), c, e.frames(), e.detections());
  }
  return out;
}

std::string formatAxis(std::size_t i, const std::optional<double>& v) {
  if (!v) return "-";
  char text[32];
  std::snprintf(text, sizeof(text), i < 3 ? "%+.3f deg" : "%+.2f cm", i < 3 ? *v : *v * 100.0);
  return text;
}

int runCalibrate(const CalibrateArgs& args) {
  if (args.rounds < 1) throw OptionError("--rounds", "must be >= 1", std::to_string(args.rounds));
  if (args.guided_rounds < 0) {
    throw OptionError("--guided-rounds", "must be >= 0", std::to_string(args.guided_rounds));
  }
  const auto positive = [](const std::optional<double>& v, const char* flag, const char* what) {
    if (v && !(std::isfinite(*v) && *v > 0)) throw OptionError(flag, what, io::formatDouble(*v));
  };
  positive(args.drift_interval, "--drift-knot-interval", "must be a positive number of seconds");
  positive(args.drift_position_fraction, "--drift-position-fraction",
           "must be a positive fraction of the distance travelled");
  positive(args.drift_heading_deg_per_m, "--drift-heading-deg-per-m",
           "must be a positive number of degrees per metre");
  calib::CheckOptions tolerances = args.tolerances;
  tolerances.tolerance_m = args.tolerance_cm / 100.0;
  tolerances.axes = calib::parseAxes(args.axes, "--axes");
  tolerances.validate();
  calib::RefinerOptions refiner;
  if (args.loss == "huber") {
    refiner.loss = calib::Loss::kHuber;
  } else if (args.loss != "cauchy") {
    throw OptionError("--loss", "must be cauchy or huber", args.loss);
  }
  if (args.loss_scale) refiner.loss_scale = *args.loss_scale;
  if (args.box_model == "cylinder") {
    refiner.box_model = calib::BoxModel::kCylinder;
  } else if (args.box_model != "cuboid") {
    throw OptionError("--box-model", "must be cuboid or cylinder", args.box_model);
  }
  if (args.max_footprint_radius) refiner.max_footprint_radius_m = *args.max_footprint_radius;
  refiner.floor_residual = !args.no_floor_residual;
  refiner.model_drift = !args.no_drift_model;
  refiner.edge_wise_loss = !args.whole_box_loss;
  if (args.drift_interval) refiner.drift_knot_interval_s = *args.drift_interval;
  if (args.drift_position_fraction) {
    refiner.drift_position_fraction = *args.drift_position_fraction;
  }
  if (args.drift_heading_deg_per_m) {
    refiner.drift_heading_deg_per_m = *args.drift_heading_deg_per_m;
  }
  refiner.guided_rounds = args.guided_rounds;
  refiner.drop_predicted_truncated = !args.keep_predicted_truncated;
  mining::MiningOptions mining_options;
  mining_options.method = "voxel";
  // Stricter pairs than mining's default (a config may set its own).
  mining_options.voxel.min_score = calib::kAssociationMinScore;
  io::OptionTable table = mining::miningOptionTable(mining_options);
  if (args.config) table.readYaml(*args.config);
  applyOptionFlags(args.mining, table);  // the command line overrides the config
  const std::string& method = mining_options.method;
  refiner.floor_z_m = mining_options.voxel.floor_z_m;
  refiner.floor_below_body = mining_options.voxel.floor_below_body;
  refiner.validate();
  if (args.out && std::filesystem::exists(*args.out) && !args.force) {
    throw DataError(*args.out, 0, "output already exists (pass --force to replace it)");
  }
  const std::unique_ptr<mining::Miner> miner = mining_options.makeMiner();

  std::vector<io::SessionReport> reports;
  const std::vector<Episode> episodes = io::readDataset(args.dataset, args.read, &reports);
  const Camera& camera = episodes.front().camera();
  for (std::size_t i = 1; i < episodes.size(); ++i) {
    if (!episodes[i].camera().body_from_camera.isApprox(camera.body_from_camera, 1e-12) ||
        !episodes[i].camera().K.isApprox(camera.K, 1e-12)) {
      throw DataError(reports[i].folder / "camera.yaml", 0,
                      "every episode must share one camera to be calibrated together",
                      reports[i].episode);
    }
  }
  // Alternate: mine with the current extrinsic, refine from the associations, until the
  // estimate moves less than 0.01° and 1 mm or the rounds run out. A round takes from seconds
  // to minutes: on a terminal, stderr says where it is.
  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  Eigen::Isometry3d current = camera.body_from_camera;
  calib::RefinementResult result;
  int rounds = 0;
  for (int round = 0; round < args.rounds; ++round) {
    const auto progress = [&](const std::string& what) {
      if (show_progress) {
        std::cerr << "round " << round + 1 << "/" << args.rounds << ": " << what << std::endl;
      }
    };
    progress("mining");
    const std::vector<Episode> mined_with = withMounting(episodes, current);
    const mining::PairSet pairs = mining::mineDataset(*miner, mined_with, args.threads);
    progress("refining");
    std::vector<calib::Associations> associations;
    for (std::size_t e = 0; e < episodes.size(); ++e) {
      associations.push_back(
          {&episodes[e], mining::groupDetections(episodes[e], mining::pairsOfEpisode(pairs, e))});
    }
    // From the previous round's estimate (the nominal stays the logged extrinsic).
    result = calib::refineExtrinsic(
        associations, refiner,
        round == 0 ? std::nullopt : std::optional<Eigen::Isometry3d>(current));
    ++rounds;
    if (!result.ok()) {
      progress("no estimate");
      break;
    }
    const double moved_deg = calib::rotationDeltaBody(current, result.refined).norm() * 180 / M_PI;
    const double moved_m = (result.refined.translation() - current.translation()).norm();
    if (show_progress) {
      std::ostringstream moved;
      moved << std::fixed << std::setprecision(3) << moved_deg << " deg, " << std::setprecision(1)
            << moved_m * 1000 << " mm";
      progress("the estimate moved " + moved.str());
    }
    current = result.refined;
    if (moved_deg < 0.01 && moved_m < 0.001) break;
  }
  const calib::CheckResult check = calib::checkCalibration(result, tolerances);

  if (args.out && result.ok()) {
    Camera refined = camera;
    refined.body_from_camera = result.refined;
    io::writeCamera(*args.out, refined);
  }
  std::ostringstream out;
  if (args.json) {
    nlohmann::json j;
    j["dataset"] = args.dataset;
    j["method"] = method;
    j["estimate"] = result.ok();
    if (!result.ok()) j["failure"] = result.failure;
    j["landmarks"] = result.landmarks;
    j["observations"] = result.observations;
    j["box_model"] = !refiner.floor_residual                         ? "centre"
                     : refiner.box_model == calib::BoxModel::kCuboid ? "cuboid"
                                                                     : "cylinder";
    j["residual_blocks"] = result.residual_blocks;
    // The robust loss per box edge (cuboid model) or per residual block.
    j["loss_per"] = refiner.lossPerEdge() ? "edge" : "block";
    j["rounds"] = rounds;
    j["solver_iterations"] = result.iterations;
    j["converged"] = result.converged;
    j["covariance"] = result.covariance_ok;
    j["rms_before_px"] = result.rms_before_px;
    j["rms_after_px"] = result.rms_after_px;
    j["guided_rounds"] = result.guided_rounds;
    j["near_border_views"] = result.near_border_views;
    j["drift_knots"] = result.drift_knots;
    j["max_drift_m"] = result.max_drift_m;
    j["max_drift_deg"] = result.max_drift_deg;
    j["axes"] = nlohmann::json::array();
    for (std::size_t i = 0; i < 6; ++i) {
      nlohmann::json axis{{"axis", calib::kAxisNames[i]},
                          {"unit", i < 3 ? "deg" : "m"},
                          {"held", result.held[i]},
                          {"status", calib::toString(check.axes[i])}};
      axis["delta"] = result.delta[i] ? nlohmann::json(*result.delta[i]) : nlohmann::json();
      axis["sigma"] = result.sigma[i] ? nlohmann::json(*result.sigma[i]) : nlohmann::json();
      j["axes"].push_back(axis);
    }
    const Eigen::Quaterniond q(result.refined.linear());
    j["body_from_camera"] = {{"translation",
                              {result.refined.translation().x(), result.refined.translation().y(),
                               result.refined.translation().z()}},
                             {"quaternion", {q.x(), q.y(), q.z(), q.w()}}};
    if (args.check) {
      j["verdict"] = calib::toString(check.verdict);
      j["reason"] = check.reason;
      j["tolerance_deg"] = tolerances.tolerance_deg;
      j["tolerance_m"] = tolerances.tolerance_m;
    }
    if (args.out && result.ok()) j["out"] = args.out->string();
    out << j.dump(2) << '\n';
  } else {
    out << "calibration of " << args.dataset << " from " << method
        << " associations: " << result.landmarks << " objects, " << result.observations
        << " observations, " << rounds << " round" << (rounds == 1 ? "" : "s") << ", "
        << result.iterations << " solver iterations\n";
    if (!result.ok()) {
      out << "no estimate: " << result.failure << "\n";
    } else {
      char line[160];
      std::snprintf(line, sizeof(line),
                    "residual RMS %.2f px with the logged extrinsic, %.2f px refined%s%s\n",
                    result.rms_before_px, result.rms_after_px,
                    result.converged ? "" : " (solver did not converge)",
                    result.covariance_ok ? "" : " (no covariance)");
      out << line;
      if (result.drift_knots > 0) {
        std::snprintf(line, sizeof(line),
                      "trajectory drift model: %zu knots, largest correction %.1f cm, %.2f deg\n",
                      result.drift_knots, result.max_drift_m * 100.0, result.max_drift_deg);
        out << line;
      }
      out << "guided matching: " << result.guided_rounds << " round"
          << (result.guided_rounds == 1 ? "" : "s");
      if (result.near_border_views > 0) {
        out << ", " << result.near_border_views << " views left out near the image border";
      }
      out << "\n\n";
      out << "  axis    change from logged      1 sigma     status\n";
      for (std::size_t i = 0; i < 6; ++i) {
        std::snprintf(
            line, sizeof(line), "  %-6s %19s %12s     %s\n", calib::kAxisNames[i],
            result.held[i] ? "held (unobservable)" : formatAxis(i, result.delta[i]).c_str(),
            formatAxis(i, result.sigma[i]).c_str(), calib::toString(check.axes[i]));
        out << line;
      }
    }
    if (args.check) {
      char line[160];
      std::snprintf(line, sizeof(line),
                    "\ncheck (tolerance %.2f deg, %.1f cm): ", tolerances.tolerance_deg,
                    tolerances.tolerance_m * 100.0);
      out << line << calib::toString(check.verdict) << " - " << check.reason << "\n";
    }
    if (args.out && result.ok()) out << "wrote " << args.out->string() << "\n";
  }
  std::cout << out.str();
  if (!result.ok()) return kExitInconclusive;
  if (!args.check) return kExitOk;
  switch (check.verdict) {
    case calib::Verdict::kPass:
      return kExitOk;
    case calib::Verdict::kFail:
      return kExitCheckFail;
    case calib::Verdict::kInconclusive:
      return kExitInconclusive;
  }
  return kExitInconclusive;
}

}  // namespace

void registerCalibrate(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Refine the camera's mounting extrinsic from mined associations; --check gives a verdict");
  sub->add_option("dataset", args->dataset, "session folder, or folder of session folders")
      ->required();
  sub->add_option("--out", args->out, "write the refined camera file (camera.yaml format)");
  sub->add_flag("--check", args->check,
                "verdict on the logged calibration: exit 0 PASS, 3 FAIL, 4 INCONCLUSIVE");
  sub->add_flag("--json", args->json, "print the report as JSON");
  sub->add_option("--tolerance-deg", args->tolerances.tolerance_deg,
                  "check: rotation tolerance per axis, degrees")
      ->capture_default_str();
  sub->add_option("--tolerance-cm", args->tolerance_cm, "check: translation tolerance per axis, cm")
      ->capture_default_str();
  sub->add_option("--axes", args->axes,
                  "check: the axes the verdict covers (roll,pitch,yaw,x,y,z; rotation, "
                  "translation); the others are reported as not checked")
      ->capture_default_str();
  sub->add_option("--max-footprint-radius", args->max_footprint_radius,
                  "largest distance from an object's centre to its nearest floor contact, m "
                  "(default 0.5; cars: 3)");
  sub->add_option("--config", args->config, "YAML mining options, as for voxmatch mine")
      ->check(CLI::ExistingFile);
  mining::MiningOptions mining_defaults;
  mining_defaults.method = "voxel";
  addOptionFlags(*sub, mining::miningOptionTable(mining_defaults), args->mining,
                 {"method", "max_depth_m", "floor_z_m"});
  sub->add_option("--rounds", args->rounds,
                  "at most this many mine-then-refine rounds (stops when the estimate settles)")
      ->capture_default_str();
  sub->add_flag("--no-floor-residual", args->no_floor_residual,
                "leave out the floor-contact residual (the camera height becomes unobservable)");
  sub->add_option("--box-model", args->box_model,
                  "how an object fills its box with the floor residual: cuboid or cylinder")
      ->capture_default_str();
  sub->add_flag("--whole-box-loss", args->whole_box_loss,
                "cuboid model: apply the robust loss to each box as a whole, not to each of "
                "its edges");
  sub->add_flag("--no-drift-model", args->no_drift_model,
                "take the logged trajectory as exact (no drift correction between revisits)");
  sub->add_option("--drift-knot-interval", args->drift_interval,
                  "drift model: seconds between trajectory knots (5)");
  sub->add_option("--drift-position-fraction", args->drift_position_fraction,
                  "drift model: 1 sigma of the position drift between knots, as a fraction of "
                  "the distance travelled (0.02)");
  sub->add_option("--drift-heading-deg-per-m", args->drift_heading_deg_per_m,
                  "drift model: 1 sigma of the heading drift between knots, degrees per metre "
                  "travelled (1)");
  sub->add_option("--guided-rounds", args->guided_rounds,
                  "rounds of guided matching after the first solve (0: only the mined groups)")
      ->capture_default_str();
  sub->add_flag("--keep-predicted-truncated", args->keep_predicted_truncated,
                "cuboid model: let guided matching keep views whose predicted box nears an "
                "image border (only boxes observed at a border are left out)");
  sub->add_option("--loss", args->loss, "robust loss: cauchy or huber")->capture_default_str();
  sub->add_option("--loss-scale", args->loss_scale, "robust loss scale, whitened units (2)");
  sub->add_option("--threads", args->threads, "mining threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop (and count) frames outside the trajectory's time span instead of failing");
  sub->add_flag("--force", args->force, "replace an existing --out file");
  sub->callback([args, &runner] { runner = [args] { return runCalibrate(*args); }; });
}

}  // namespace voxmatch::cli
