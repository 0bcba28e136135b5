// voxmatch calibrate DATASET [--out camera.yaml] [--check] [--json]: refines the camera's
// mounting extrinsic from mined associations (alternating mining and refinement) and, with
// --check, gives a verdict on the logged calibration.

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "option_flags.hpp"
#include "scale_out.hpp"
#include "voxmatch/calib/calibrate.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/progress.hpp"
#include "voxmatch/dist/assignment.hpp"
#include "voxmatch/dist/cluster.hpp"
#include "voxmatch/io/atomic_file.hpp"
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

// The refiner's options that calibrate has flags for (calib::refinerOptionSchema()).
const std::set<std::string> kRefinerFlags = {"floor_residual",
                                             "box_model",
                                             "max_footprint_radius_m",
                                             "loss",
                                             "loss_scale",
                                             "edge_wise_loss",
                                             "model_drift",
                                             "drift_knot_interval_s",
                                             "drift_position_fraction",
                                             "drift_heading_deg_per_m",
                                             "guided_rounds",
                                             "drop_predicted_truncated",
                                             "verify_gate",
                                             "jackknife",
                                             "model_sigma_deg",
                                             "model_sigma_m"};

struct CalibrateArgs {
  std::string dataset;
  std::optional<std::filesystem::path> out;
  std::optional<std::filesystem::path> config;
  OptionFlags mining;   ///< --method, --max-depth, --floor-z: override the config's
  OptionFlags refiner;  ///< the refiner's options (kRefinerFlags)
  bool check = false;
  bool json = false;
  int rounds = 3;
  calib::CheckOptions tolerances;
  double tolerance_cm = 2.0;
  std::string axes = "roll,pitch,yaw,x,y,z";
  int threads = 0;
  std::string max_memory;
  bool force = false;
  bool per_robot = false;
  io::ReadOptions read;
};

// The groups of episodes as bytes: per episode its detections' groups.
std::string packGroups(const std::vector<std::vector<std::size_t>>& groups) {
  dist::Packer p;
  for (const auto& g : groups) {
    p.u64(g.size());
    for (const std::size_t v : g) p.u64(v);
  }
  return p.take();
}

// One round's mining across the ranks of an MPI job, as rank 0 drives it and the other ranks
// serve it: rank 0 broadcasts "mine" and the mounting, every rank mines its own episodes, and
// rank 0 gathers their groups into dataset order. Rank 0 broadcasts "stop" when it is done
// (destructor), unless a round failed, which every rank then knows already.
class RankRounds {
 public:
  RankRounds(dist::Cluster& cluster, const SessionPlan& plan, std::vector<Episode> own,
             const mining::Miner& miner, const calib::CalibrationOptions& options)
      : cluster_(cluster), plan_(plan), own_(std::move(own)), miner_(miner), options_(options) {}
  RankRounds(const RankRounds&) = delete;
  RankRounds& operator=(const RankRounds&) = delete;
  ~RankRounds() {
    if (cluster_.root() && listening_) (void)cluster_.broadcast(std::uint64_t{0});
  }

  // Rank 0: the groups of every episode for one round.
  std::vector<std::vector<std::size_t>> operator()(const Eigen::Isometry3d& body_from_camera) {
    (void)cluster_.broadcast(std::uint64_t{1});
    dist::Packer mounting;
    for (int k = 0; k < 16; ++k) mounting.f64(body_from_camera.matrix().data()[k]);
    (void)cluster_.broadcast(mounting.take());
    const std::vector<std::string> parts = mineOwn(body_from_camera);
    std::vector<std::vector<std::size_t>> groups(plan_.sessions.size());
    for (int r = 0; r < cluster_.size(); ++r) {
      dist::Unpacker u(parts[static_cast<std::size_t>(r)]);
      for (const std::size_t i : dist::itemsOf(plan_.owner, r)) {
        const std::uint64_t n = u.u64();
        for (std::uint64_t k = 0; k < n; ++k) groups[i].push_back(u.u64());
      }
    }
    return groups;
  }

  // The other ranks: mine every round rank 0 asks for.
  void serve() {
    while (cluster_.broadcast(std::uint64_t{0}) == 1) {
      const std::string bytes = cluster_.broadcast(std::string());
      dist::Unpacker u(bytes);
      Eigen::Isometry3d body_from_camera;
      for (int k = 0; k < 16; ++k) body_from_camera.matrix().data()[k] = u.f64();
      (void)mineOwn(body_from_camera);
    }
  }

 private:
  std::vector<std::string> mineOwn(const Eigen::Isometry3d& body_from_camera) {
    std::string groups;
    try {
      cluster_.agree("calibrate: mine a round", [&] {
        groups = packGroups(calib::mineGroups(own_, miner_, options_, body_from_camera));
      });
    } catch (...) {
      listening_ = false;  // every rank left the rounds with this error
      throw;
    }
    return cluster_.gather(groups);
  }

  dist::Cluster& cluster_;
  const SessionPlan& plan_;
  std::vector<Episode> own_;
  const mining::Miner& miner_;
  const calib::CalibrationOptions& options_;
  bool listening_ = true;
};

// The exit code of one calibration: 4 without an estimate; with the check, its verdict.
int exitCode(const calib::CalibrationReport& report, bool check) {
  if (!report.refinement.ok()) return kExitInconclusive;
  if (!check) return kExitOk;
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

// What one robot's calibration hands to rank 0.
struct RobotOutcome {
  std::string report;  ///< reportText or reportJson
  std::string camera;  ///< formatCamera of the refined camera; empty without an estimate
  std::string verdict;
  std::uint64_t exit_code = kExitOk;
};

// --per-robot: every robot of the dataset calibrated apart, the robots shared among the ranks
// by size (each rank calibrates its robots whole, mining on its threads); rank 0 prints every
// report in the robots' order, a summary table, and writes DIR/ROBOT.yaml for each estimate.
int calibrateRobots(const CalibrateArgs& args, const calib::CalibrationOptions& options,
                    const mining::MiningOptions& mining_options, const mining::Miner& miner) {
  namespace fs = std::filesystem;
  dist::Cluster& cluster = dist::Cluster::world();
  std::vector<io::RobotSessions> robots;
  std::vector<int> owner;
  cluster.agree("calibrate: list the robots", [&] {
    if (!cluster.root()) return;
    robots = io::groupByRobot(io::listSessions(args.dataset), args.dataset);
    std::vector<double> costs;
    for (const io::RobotSessions& robot : robots) {
      double cost = 0.0;
      for (const fs::path& session : robot.sessions) cost += dist::sessionCost(session);
      costs.push_back(cost);
    }
    owner = dist::balancedAssignment(costs, cluster.size());
  });
  {
    dist::Packer p;
    p.u64(robots.size());
    for (std::size_t r = 0; r < robots.size(); ++r) {
      p.str(robots[r].name);
      p.u64(static_cast<std::uint64_t>(owner[r]));
      p.u64(robots[r].sessions.size());
      for (const fs::path& session : robots[r].sessions) p.str(session.string());
    }
    const std::string bytes = cluster.broadcast(p.take());
    if (!cluster.root()) {
      dist::Unpacker u(bytes);
      robots.resize(u.u64());
      owner.clear();
      for (io::RobotSessions& robot : robots) {
        robot.name = u.str();
        owner.push_back(static_cast<int>(u.u64()));
        robot.sessions.resize(u.u64());
        for (fs::path& session : robot.sessions) session = u.str();
      }
    }
  }
  std::optional<io::StagedFolder> staged;
  cluster.agree("calibrate: stage the output", [&] {
    if (cluster.root() && args.out) staged.emplace(*args.out, args.force);
  });
  const std::vector<std::size_t> mine = dist::itemsOf(owner, cluster.rank());
  ProgressBar progress(cluster.distributed()
                           ? "calibrating robots (rank 0 of " + std::to_string(cluster.size()) + ")"
                           : "calibrating robots",
                       mine.size(), "robot");
  std::string outcomes;
  cluster.agree("calibrate: the robots", [&](std::uint64_t& failure_key) {
    dist::Packer p;
    for (const std::size_t r : mine) {
      failure_key = r;  // the first robot's error, as one process meets them in order
      const io::RobotSessions& robot = robots[r];
      std::vector<io::SessionReport> sessions;
      const std::vector<Episode> episodes = io::readSessions(robot.sessions, args.read, &sessions);
      if (const auto other = calib::firstCameraMismatch(episodes)) {
        throw DataError(sessions[*other].folder / "camera.yaml", 0,
                        "every session of robot " + robot.name +
                            " must share one camera to be calibrated together",
                        sessions[*other].episode);
      }
      const calib::CalibrationReport report = calib::calibrate(episodes, miner, options);
      calib::ReportContext context{robot.name, mining_options.method, args.check, std::nullopt};
      RobotOutcome o;
      if (report.refinement.ok()) {
        Camera refined = episodes.front().camera();
        refined.body_from_camera = report.refinement.refined;
        o.camera = io::formatCamera(refined);
        if (args.out) context.out = (*args.out / (robot.name + ".yaml")).string();
      }
      o.report = args.json ? calib::reportJson(report, options, context)
                           : calib::reportText(report, options, context);
      o.exit_code = static_cast<std::uint64_t>(exitCode(report, args.check));
      o.verdict = !report.refinement.ok() ? "no estimate"
                  : !args.check           ? "estimated"
                                          : calib::toString(report.check.verdict);
      p.str(o.report);
      p.str(o.camera);
      p.str(o.verdict);
      p.u64(o.exit_code);
      progress.advance();
    }
    outcomes = p.take();
  });
  progress.finish();
  const std::vector<std::string> parts = cluster.gather(outcomes);
  int code = kExitOk;
  std::string printed;
  cluster.agree("calibrate: write the robots", [&] {
    if (!cluster.root()) return;
    std::vector<RobotOutcome> all(robots.size());
    for (int rank = 0; rank < cluster.size(); ++rank) {
      dist::Unpacker u(parts[static_cast<std::size_t>(rank)]);
      for (const std::size_t r : dist::itemsOf(owner, rank)) {
        all[r].report = u.str();
        all[r].camera = u.str();
        all[r].verdict = u.str();
        all[r].exit_code = u.u64();
      }
    }
    std::size_t fail = 0, inconclusive = 0;
    for (const RobotOutcome& o : all) {
      fail += o.exit_code == kExitCheckFail;
      inconclusive += o.exit_code == kExitInconclusive;
    }
    code = fail > 0 ? kExitCheckFail : inconclusive > 0 ? kExitInconclusive : kExitOk;
    std::ostringstream out;
    if (args.json) {
      nlohmann::json j;
      j["robots"] = nlohmann::json::array();
      for (std::size_t r = 0; r < robots.size(); ++r) {
        nlohmann::json robot;
        robot["robot"] = robots[r].name;
        robot["sessions"] = robots[r].sessions.size();
        robot["verdict"] = all[r].verdict;
        robot["report"] = nlohmann::json::parse(all[r].report);
        j["robots"].push_back(std::move(robot));
      }
      j["fail"] = fail;
      j["inconclusive"] = inconclusive;
      out << j.dump(2) << "\n";
    } else {
      for (std::size_t r = 0; r < robots.size(); ++r) {
        out << "== robot " << robots[r].name << " (" << robots[r].sessions.size() << " session"
            << (robots[r].sessions.size() == 1 ? "" : "s") << ")\n"
            << all[r].report << "\n";
      }
      out << "| robot | sessions | verdict |\n|---|---:|---|\n";
      for (std::size_t r = 0; r < robots.size(); ++r) {
        out << "| " << robots[r].name << " | " << robots[r].sessions.size() << " | "
            << all[r].verdict << " |\n";
      }
      out << robots.size() << " robot" << (robots.size() == 1 ? "" : "s") << ": " << fail
          << " FAIL, " << inconclusive << " INCONCLUSIVE or without an estimate\n";
    }
    printed = out.str();
    if (staged) {
      for (std::size_t r = 0; r < robots.size(); ++r) {
        if (all[r].camera.empty()) continue;
        io::writeFileAtomically(staged->path() / (robots[r].name + ".yaml"), all[r].camera);
      }
      staged->commit();
    }
  });
  std::cout << printed;
  return code;
}

int runCalibrate(const CalibrateArgs& args) {
  if (args.rounds < 1) throw OptionError("--rounds", "must be >= 1", std::to_string(args.rounds));
  calib::CheckOptions tolerances = args.tolerances;
  tolerances.tolerance_m = args.tolerance_cm / 100.0;
  tolerances.axes = calib::parseAxes(args.axes, "--axes");
  tolerances.validate();
  calib::CalibrationOptions options;
  options.check = tolerances;
  options.rounds = args.rounds;
  options.threads = args.threads;
  options.max_memory_bytes = memoryBudget(args.max_memory);
  calib::RefinerOptions& refiner = options.refiner;
  io::OptionTable refiner_table;
  refiner_table.add("refiner", calib::refinerOptionSchema(), refiner);
  applyOptionFlags(args.refiner, refiner_table);
  mining::MiningOptions mining_options;
  mining_options.method = "voxel";
  // Stricter pairs than mining's default, scored as the calibration was measured (a config
  // may set its own).
  mining_options.voxel = calib::associationVoxelOptions();
  io::OptionTable table = mining::miningOptionTable(mining_options);
  if (args.config) table.readYaml(*args.config);
  applyOptionFlags(args.mining, table);  // the command line overrides the config
  table.validateNamingTheFile([&] { mining_options.validate(); });
  refiner.floor_z_m = mining_options.voxel.floor_z_m;
  refiner.floor_below_body = mining_options.voxel.floor_below_body;
  options.validate();
  if (args.out) {
    io::requireOutputApart(
        "--out", *args.out,
        {{"the dataset", args.dataset}, {"the --config file", args.config.value_or("")}});
  }
  if (args.out && std::filesystem::exists(*args.out) && !args.force) {
    throw DataError(*args.out, 0, "output already exists (pass --force to replace it)");
  }
  const std::unique_ptr<mining::Miner> miner = mining_options.makeMiner();
  if (args.per_robot) return calibrateRobots(args, options, mining_options, *miner);

  // Under MPI each round's mining is shared among the ranks; rank 0 reads the whole dataset
  // (the refinement needs every episode) and solves.
  dist::Cluster& cluster = dist::Cluster::world();
  std::optional<SessionPlan> plan;
  if (cluster.distributed()) plan = planSessions(cluster, args.dataset);
  io::Dataset dataset;
  std::vector<Episode> own;  // this rank's share of the mining, under MPI
  cluster.agree("calibrate: read the sessions", [&](std::uint64_t& failure_key) {
    if (cluster.root()) {
      dataset = io::loadDataset(args.dataset, args.read);
      if (const auto other = calib::firstCameraMismatch(dataset.episodes)) {
        throw DataError(dataset.sessions[*other].folder / "camera.yaml", 0,
                        "every episode must share one camera to be calibrated together",
                        dataset.sessions[*other].episode);
      }
      if (plan) {
        for (const std::size_t i : dist::itemsOf(plan->owner, 0)) {
          own.push_back(dataset.episodes[i]);
        }
      }
      return;
    }
    failure_key = 1;  // rank 0 reads every session: its error comes first
    for (const std::size_t i : dist::itemsOf(plan->owner, cluster.rank())) {
      own.push_back(io::readSession(plan->sessions[i], args.read));
    }
  });
  std::optional<RankRounds> ranks;
  if (plan) ranks.emplace(cluster, *plan, std::move(own), *miner, options);
  if (!cluster.root()) {
    ranks->serve();
    return kExitOk;
  }
  const std::vector<Episode>& episodes = dataset.episodes;
  // A round takes from seconds to minutes: on a terminal, stderr says where it is.
  ProgressBar progress("calibrating", static_cast<std::size_t>(args.rounds), "round");
  calib::RoundGroups round_groups;
  if (ranks) round_groups = [&](const Eigen::Isometry3d& m) { return (*ranks)(m); };
  calib::CalibrationReport report = calib::calibrate(
      episodes, *miner, options,
      [&](int round, const std::string& what) {
        progress.update(static_cast<std::size_t>(round - 1),
                        "round " + std::to_string(round) + ": " + what);
      },
      round_groups);
  ranks.reset();  // the other ranks stop serving
  progress.update(static_cast<std::size_t>(report.rounds));
  progress.finish();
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
  return exitCode(report, args.check);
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
  sub->add_option("--config", args->config, "YAML mining options, as for voxmatch mine")
      ->check(CLI::ExistingFile);
  mining::MiningOptions mining_defaults;
  mining_defaults.method = "voxel";
  mining_defaults.voxel = calib::associationVoxelOptions();
  addOptionFlags(*sub, mining::miningOptionTable(mining_defaults), args->mining,
                 {"method", "max_depth_m", "floor_z_m"});
  sub->add_option("--rounds", args->rounds,
                  "at most this many mine-then-refine rounds (stops when the estimate settles)")
      ->capture_default_str();
  calib::RefinerOptions refiner_defaults;
  io::OptionTable refiner_table;
  refiner_table.add("refiner", calib::refinerOptionSchema(), refiner_defaults);
  addOptionFlags(*sub, refiner_table, args->refiner, kRefinerFlags);
  addMaxMemoryFlag(*sub, args->max_memory);
  sub->add_option("--threads", args->threads, "mining threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop (and count) frames outside the trajectory's time span instead of failing");
  sub->add_flag("--per-robot", args->per_robot,
                "calibrate each robot (the folder holding its sessions) apart; --out is then a "
                "folder of ROBOT.yaml, and --check exits 3 if any robot FAILs");
  sub->add_flag("--force", args->force, "replace an existing --out file (folder with --per-robot)");
  sub->callback([args, &runner] { runner = [args] { return runCalibrate(*args); }; });
}

}  // namespace voxmatch::cli
