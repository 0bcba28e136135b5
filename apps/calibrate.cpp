// voxmatch calibrate DATASET [--out camera.yaml] [--check] [--json]: refines the camera's
// mounting extrinsic from mined associations (alternating mining and refinement) and, with
// --check, gives a verdict on the logged calibration.

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <unistd.h>

#include "commands.hpp"
#include "option_flags.hpp"
#include "voxmatch/calib/calibrate.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/io/dataset.hpp"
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
  calib::CalibrationOptions options;
  options.check = tolerances;
  options.rounds = args.rounds;
  options.threads = args.threads;
  calib::RefinerOptions& refiner = options.refiner;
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
  refiner.floor_z_m = mining_options.voxel.floor_z_m;
  refiner.floor_below_body = mining_options.voxel.floor_below_body;
  options.validate();
  if (args.out && std::filesystem::exists(*args.out) && !args.force) {
    throw DataError(*args.out, 0, "output already exists (pass --force to replace it)");
  }
  const std::unique_ptr<mining::Miner> miner = mining_options.makeMiner();

  const io::Dataset dataset = io::loadDataset(args.dataset, args.read);
  const std::vector<Episode>& episodes = dataset.episodes;
  if (const auto other = calib::firstCameraMismatch(episodes)) {
    throw DataError(dataset.sessions[*other].folder / "camera.yaml", 0,
                    "every episode must share one camera to be calibrated together",
                    dataset.sessions[*other].episode);
  }
  // A round takes from seconds to minutes: on a terminal, stderr says where it is.
  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  const calib::CalibrationReport report =
      calib::calibrate(episodes, *miner, options, [&](int round, const std::string& what) {
        if (show_progress)
          std::cerr << "round " << round << "/" << args.rounds << ": " << what << std::endl;
      });
  const calib::RefinementResult& result = report.refinement;
  calib::ReportContext context{args.dataset, mining_options.method, args.check, std::nullopt};
  if (args.out && result.ok()) {
    Camera refined = episodes.front().camera();
    refined.body_from_camera = result.refined;
    io::writeCamera(*args.out, refined);
    context.out = args.out->string();
  }
  std::ostringstream out;
  out << (args.json ? calib::reportJson(report, options, context)
                    : calib::reportText(report, options, context));
  std::cout << out.str();
  if (!result.ok()) return kExitInconclusive;
  if (!args.check) return kExitOk;
  switch (report.check.verdict) {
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
