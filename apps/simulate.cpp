// voxmatch simulate --out DATASET: synthetic robot-vacuum homes with ground truth.

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "perturbation_options.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/progress.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::cli {
namespace {

struct SimulateArgs {
  std::string preset = "demo";
  std::filesystem::path out;
  std::optional<std::uint64_t> seed;
  std::optional<int> homes;
  std::optional<std::string> clutter;
  std::optional<double> density;
  std::optional<std::string> rooms;
  std::optional<double> drift;
  std::optional<double> jitter_position;
  std::optional<double> jitter_yaw;
  std::optional<double> frame_rate;
  std::optional<std::filesystem::path> camera;
  std::vector<double> perturb_rotation;
  std::vector<double> perturb_translation;
  std::optional<std::string> appearance;
  std::optional<std::filesystem::path> appearance_root;
  std::optional<std::string> instance_split;
  int crop_size = io::CropOptions{}.size_px;
  double crop_margin = io::CropOptions{}.margin;
  bool frames = false;
  int threads = 0;
  bool force = false;
  bool no_plot = false;
};

// Where --appearance eth80 looks when --appearance-root is not given.
std::filesystem::path findEth80Root() {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("VOXMATCH_ETH80")) candidates.emplace_back(env);
  candidates.emplace_back("data/eth80");
  candidates.emplace_back("../shared/data/eth80");
  std::string looked;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c / "views.csv", ec)) return c;
    looked += (looked.empty() ? "" : ", ") + c.string();
  }
  throw OptionError("--appearance-root",
                    "the ETH-80 folder (with views.csv) was not found; pass its path", looked);
}

sim::SimulatorOptions buildOptions(const SimulateArgs& a) {
  const auto preset = sim::parsePreset(a.preset);
  if (!preset) throw OptionError("--preset", "must be tiny, demo or paper", a.preset);
  sim::SimulatorOptions o = sim::SimulatorOptions::preset(*preset);
  if (a.seed) o.seed = *a.seed;
  if (a.homes) o.homes = *a.homes;
  if (a.clutter) {
    const auto level = sim::parseClutterLevel(*a.clutter);
    if (!level)
      throw OptionError("--clutter", "must be sparse, normal, cluttered or mixed", *a.clutter);
    o.home.clutter = *level;
  }
  if (a.density) o.home.density_per_m2 = *a.density;
  if (a.rooms) {
    int lo = 0, hi = 0;
    char extra = 0;
    const int n = std::sscanf(a.rooms->c_str(), "%d-%d%c", &lo, &hi, &extra);
    if (n == 1) hi = lo;
    if (n != 1 && n != 2) throw OptionError("--rooms", "expected N or MIN-MAX", *a.rooms);
    o.home.min_rooms = lo;
    o.home.max_rooms = hi;
  }
  if (a.drift) o.pose_noise.drift_fraction = *a.drift;
  if (a.jitter_position) o.pose_noise.jitter_position_m = *a.jitter_position;
  if (a.jitter_yaw) o.pose_noise.jitter_yaw_deg = *a.jitter_yaw;
  if (a.frame_rate) o.frame_rate_hz = *a.frame_rate;
  if (a.camera) o.camera = io::readCamera(*a.camera);
  o.perturbation = perturbationFromOptions(a.perturb_rotation, a.perturb_translation);
  if (a.appearance && *a.appearance != "eth80") {
    throw OptionError("--appearance", "must be eth80", *a.appearance);
  }
  if (!a.appearance && (a.appearance_root || a.instance_split || a.frames)) {
    throw OptionError(a.appearance_root  ? "--appearance-root"
                      : a.instance_split ? "--instance-split"
                                         : "--frames",
                      "needs --appearance eth80");
  }
  if (a.appearance) {
    o.appearance.root = a.appearance_root ? *a.appearance_root : findEth80Root();
    if (a.instance_split) {
      const auto split = sim::InstanceSplit::parse(*a.instance_split);
      if (!split) {
        throw OptionError("--instance-split", "expected INSTANCES:HOMES, e.g. 7:8",
                          *a.instance_split);
      }
      o.appearance.split = *split;
    }
    o.appearance.crop = {a.crop_size, a.crop_margin};
    o.appearance.frames = a.frames;
  }
  if (a.threads < 0)
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(a.threads));
  o.validate();
  return o;
}

int runSimulate(const SimulateArgs& args) {
  const sim::SimulatorOptions options = buildOptions(args);
  io::requireOutputApart("--out", args.out,
                         {{"the --camera file", args.camera.value_or("")},
                          {"the ETH-80 root", options.appearance.root}});
  const auto start = std::chrono::steady_clock::now();
  ProgressBar progress("simulating", static_cast<std::size_t>(options.homes), "home");
  const auto summary =
      sim::simulateDataset(options, args.out, args.force, !args.no_plot, args.threads,
                           [&](int done, int) { progress.update(static_cast<std::size_t>(done)); });
  progress.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream out;
  out << "simulated " << summary.homes << " home" << (summary.homes == 1 ? "" : "s") << " ("
      << args.preset << ", seed " << options.seed << ") into " << args.out.string() << ": "
      << summary.frames << " frames, " << summary.detections << " detections, " << summary.objects
      << " objects, in " << std::fixed;
  out.precision(1);
  out << seconds << " s\n";
  if (!args.no_plot) {
    out << "bird's-eye plot of each home: " << (args.out / sim::homeName(0) / "home.png").string()
        << (summary.homes > 1 ? " (and likewise for the others)" : "") << "\n";
  }
  if (options.appearance.enabled()) {
    out << "crops of every detection (" << options.appearance.crop.size_px << "x"
        << options.appearance.crop.size_px << " px, ETH-80 instances from "
        << options.appearance.root.string()
        << "): " << (args.out / sim::homeName(0) / "crops").string() << "/DETECTION_ID.png"
        << (options.appearance.frames ? "; frames in images/" : "") << "\n";
  }
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerSimulate(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Simulate robot-vacuum homes with ground truth (session folders + plots)");
  sub->add_option("--out", args->out, "dataset folder to write (one session per home)")->required();
  sub->add_option("--preset", args->preset,
                  "tiny (tests), demo (one cluttered home), paper (300 homes)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed (default 1)");
  sub->add_option("--homes", args->homes, "number of homes (default: the preset's)");
  sub->add_option("--clutter", args->clutter, "sparse, normal, cluttered or mixed");
  sub->add_option("--density", args->density, "clutter objects per m² of free floor");
  sub->add_option("--rooms", args->rooms, "rooms per home: N or MIN-MAX (1-6)");
  sub->add_option("--drift", args->drift, "VSLAM drift as a fraction of distance (default 0.015)");
  sub->add_option("--jitter-position", args->jitter_position,
                  "per-frame pose jitter, m (default 0.003)");
  sub->add_option("--jitter-yaw", args->jitter_yaw, "per-frame yaw jitter, degrees (default 0.3)");
  sub->add_option("--frame-rate", args->frame_rate, "frames per second (default 10)");
  sub->add_option("--camera", args->camera,
                  "camera file of your own rig (default: calib/vacuum_640x480.yaml)")
      ->check(CLI::ExistingFile);
  sub->add_option("--perturb-rotation", args->perturb_rotation,
                  "true mounting error roll,pitch,yaw in degrees (camera.yaml keeps the nominal)")
      ->delimiter(',');
  sub->add_option("--perturb-translation", args->perturb_translation,
                  "true mounting offset x,y,z in metres, body frame")
      ->delimiter(',');
  sub->add_option("--appearance", args->appearance,
                  "eth80: clutter objects are ETH-80 instances, every detection gets a crop "
                  "(crops/DETECTION_ID.png)");
  sub->add_option("--appearance-root", args->appearance_root,
                  "the ETH-80 folder (default: $VOXMATCH_ETH80, data/eth80 or "
                  "../shared/data/eth80)");
  sub->add_option("--instance-split", args->instance_split,
                  "INSTANCES:HOMES, e.g. 7:8: homes 1-8 show instances 1-7 of each category, "
                  "the other homes the rest");
  sub->add_option("--crop-size", args->crop_size, "crop side, px (8-1024)")->capture_default_str();
  sub->add_option("--crop-margin", args->crop_margin,
                  "context around each box, fraction of its longer side (0-2)")
      ->capture_default_str();
  sub->add_flag("--frames", args->frames,
                "also render the frames that hold a detection to images/ (slow)");
  sub->add_option("--threads", args->threads, "worker threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->add_flag("--no-plot", args->no_plot, "skip the bird's-eye PNG of each home");
  sub->callback([args, &runner] { runner = [args] { return runSimulate(*args); }; });
}

}  // namespace voxmatch::cli
