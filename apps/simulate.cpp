// voxmatch simulate --out DATASET: synthetic robot-vacuum homes with ground truth.

#include <unistd.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "perturbation_options.hpp"
#include "voxmatch/core/error.hpp"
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
  int threads = 0;
  bool force = false;
  bool no_plot = false;
};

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
  if (a.threads < 0)
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(a.threads));
  o.validate();
  return o;
}

int runSimulate(const SimulateArgs& args) {
  const sim::SimulatorOptions options = buildOptions(args);
  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  const auto start = std::chrono::steady_clock::now();
  const auto summary = sim::simulateDataset(
      options, args.out, args.force, !args.no_plot, args.threads, [&](int done, int total) {
        if (show_progress)
          std::cerr << "\rsimulating homes: " << done << "/" << total << std::flush;
      });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (show_progress) std::cerr << "\n";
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
  sub->add_option("--threads", args->threads, "worker threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->add_flag("--no-plot", args->no_plot, "skip the bird's-eye PNG of each home");
  sub->callback([args, &runner] { runner = [args] { return runSimulate(*args); }; });
}

}  // namespace voxmatch::cli
