// voxmatch compare DATASET --out DIR: every miner on identical input, evaluated side by side,
// optionally over a grid of settings; comparison.md/.csv/.json and PNG charts.
//
// Each run is a `voxmatch mine` child process (this same executable), so that its wall time
// and peak resident memory (wait4) are its own and its pairs are exactly what `mine` writes;
// the pairs are then evaluated here as `voxmatch evaluate` does.

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "ground_truth.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/eval/comparison.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/mining_options.hpp"
#include "voxmatch/mining/pair_io.hpp"
#include "voxmatch/sim/simulator.hpp"

extern char** environ;

namespace voxmatch::cli {
namespace {

namespace fs = std::filesystem;

struct CompareArgs {
  std::optional<std::string> dataset;
  fs::path out;
  std::optional<fs::path> config;
  std::optional<std::string> methods;
  std::optional<std::string> max_depths;
  std::optional<std::string> voxel_sizes;
  std::optional<std::string> carve;
  std::optional<std::string> clutter;
  std::optional<std::uint64_t> seed;
  std::optional<int> homes;
  std::optional<fs::path> mine_config;
  std::optional<double> target_precision;
  int threads = 0;
  bool maps = false;
  bool force = false;
};

std::vector<std::string> splitList(const std::string& text) {
  const auto items = io::splitCommas(text);
  return {items.begin(), items.end()};
}

// The study: from --config, or one dataset named on the command line; flags override the grid.
eval::StudyConfig buildStudy(const CompareArgs& a) {
  eval::StudyConfig study;
  if (a.config) study = eval::readStudyConfig(*a.config);
  if (a.dataset) {
    if (!study.datasets.empty()) {
      throw OptionError("DATASET", "the config names datasets already; give one or the other",
                        *a.dataset);
    }
    eval::StudyDataset d;
    if (fs::exists(*a.dataset)) {
      d.path = *a.dataset;
      d.name = fs::path(*a.dataset).lexically_normal().filename().string();
      if (d.name.empty())
        d.name = fs::path(*a.dataset).lexically_normal().parent_path().filename().string();
    } else if (sim::parsePreset(*a.dataset)) {
      d.preset = *a.dataset;
      d.name = *a.dataset;
    } else {
      throw DataError(*a.dataset, 0,
                      "no such dataset folder, nor a simulator preset (tiny, demo, paper)");
    }
    study.datasets.push_back(d);
  }
  if (study.datasets.empty()) {
    throw OptionError("DATASET", "name a dataset (folder or preset) or a --config with datasets:");
  }
  // Preset options from the command line.
  if (a.seed || a.homes || a.clutter) {
    std::vector<eval::StudyDataset> expanded;
    for (const auto& d : study.datasets) {
      if (d.preset.empty()) {
        throw OptionError(a.clutter ? "--clutter"
                          : a.seed  ? "--seed"
                                    : "--homes",
                          "applies to simulator presets only", d.path.string());
      }
      eval::StudyDataset base = d;
      if (a.seed) base.seed = *a.seed;
      if (a.homes) base.homes = *a.homes;
      if (!a.clutter) {
        expanded.push_back(base);
        continue;
      }
      const auto levels = splitList(*a.clutter);
      for (const auto& level : levels) {
        eval::StudyDataset one = base;
        one.clutter = level;
        if (levels.size() > 1) one.name = d.name + "_" + level;
        expanded.push_back(one);
      }
    }
    study.datasets = expanded;
  }
  if (a.mine_config) {
    for (auto& d : study.datasets) d.mine_config = *a.mine_config;
  }
  if (a.methods) study.grid.methods = splitList(*a.methods);
  if (a.max_depths) study.grid.max_depths_m = eval::parseNumberList(*a.max_depths, "--max-depths");
  if (a.voxel_sizes) {
    study.grid.voxel_sizes_m = eval::parseNumberList(*a.voxel_sizes, "--voxel-sizes");
  }
  if (a.carve) {
    if (*a.carve == "on") {
      study.grid.carve = {true};
    } else if (*a.carve == "off") {
      study.grid.carve = {false};
    } else if (*a.carve == "both") {
      study.grid.carve = {true, false};
    } else {
      throw OptionError("--carve", "must be on, off or both", *a.carve);
    }
  }
  if (a.target_precision) study.target_precision = *a.target_precision;
  study.validate();
  for (const auto& d : study.datasets) {
    if (!d.path.empty() && !fs::exists(d.path)) {
      throw DataError(d.path, 0, "dataset " + d.name + ": no such folder");
    }
    if (d.mine_config) {
      // Read now so that a bad file fails before any work is done.
      mining::MiningOptions options;
      mining::miningOptionTable(options).readYaml(*d.mine_config);
    }
  }
  if (a.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(a.threads));
  }
  return study;
}

struct ChildResult {
  double seconds = 0.0;
  double peak_rss_mib = 0.0;
};

// Runs this executable with `args`, stdout and stderr to `log`; throws DataError with the
// log's last line when it fails.
ChildResult runChild(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>("voxmatch"));
  for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw DataError("/proc/self/exe", 0, "cannot start a child process", std::strerror(spawned));
  }
  int status = 0;
  rusage usage{};
  while (::wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) throw DataError(log, 0, "waiting for a child process failed");
  }
  ChildResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.peak_rss_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string last, line;
    std::ifstream in(log);
    while (std::getline(in, line)) {
      if (!line.empty()) last = line;
    }
    throw DataError(log, 0, "`voxmatch " + args.front() + "` failed", last);
  }
  return r;
}

int runCompare(const CompareArgs& args) {
  const eval::StudyConfig study = buildStudy(args);
  std::vector<std::vector<eval::RunSetting>> runs;
  std::size_t total = 0;
  for (const auto& d : study.datasets) {
    runs.push_back(study.grid.expand(d.name));
    total += runs.back().size();
  }
  io::StagedFolder staged(args.out, args.force);
  const fs::path root = staged.path();
  fs::create_directories(root / "runs");
  std::vector<eval::RunResult> results;
  std::size_t done = 0;
  const std::string threads = std::to_string(args.threads);
  for (std::size_t di = 0; di < study.datasets.size(); ++di) {
    const eval::StudyDataset& d = study.datasets[di];
    fs::path folder = d.path;
    if (!d.preset.empty()) {
      // Simulated as `voxmatch simulate` would, into DIR/data/NAME.
      folder = root / "data" / d.name;
      fs::create_directories(root / "data");
      std::vector<std::string> sim = {"simulate",      "--preset",  d.preset, "--out",
                                      folder.string(), "--threads", threads};
      if (d.seed) sim.insert(sim.end(), {"--seed", std::to_string(*d.seed)});
      if (d.homes) sim.insert(sim.end(), {"--homes", std::to_string(*d.homes)});
      if (d.clutter) sim.insert(sim.end(), {"--clutter", *d.clutter});
      std::cerr << "simulating " << d.name << " (" << d.preset << ")\n";
      runChild(sim, root / "data" / (d.name + ".log"));
    }
    const GroundTruthDataset data = readGroundTruthDataset(folder, {}, "compare");
    for (const eval::RunSetting& setting : runs[di]) {
      const std::string id = setting.id();
      std::vector<std::string> mine = {
          "mine",      folder.string(), "--out",       (root / "runs" / id).string(),
          "--method",  setting.method,  "--max-depth", io::formatDouble(setting.max_depth_m),
          "--threads", threads};
      if (d.mine_config) mine.insert(mine.end(), {"--config", d.mine_config->string()});
      if (setting.voxel_size_m) {
        mine.insert(mine.end(), {"--voxel-size", io::formatDouble(*setting.voxel_size_m)});
      }
      if (setting.carve && !*setting.carve) mine.emplace_back("--no-carve");
      if (setting.method == "voxel" && !args.maps) mine.emplace_back("--no-maps");
      ++done;
      std::cerr << "[" << done << "/" << total << "] " << setting.dataset << ": "
                << setting.variant() << ", max depth " << io::formatDouble(setting.max_depth_m)
                << " m ... " << std::flush;
      const ChildResult cost = runChild(mine, root / "runs" / (id + ".log"));
      eval::RunResult r;
      r.setting = setting;
      r.seconds = cost.seconds;
      r.peak_rss_mib = cost.peak_rss_mib;
      r.pairs_file = fs::path("runs") / id / "pairs.csv";
      const mining::PairSet pairs = mining::readPairsCsv(root / r.pairs_file, data.episodes);
      eval::EvaluationOptions options;
      options.max_depth_m = setting.max_depth_m;
      options.target_precision = study.target_precision;
      r.evaluation = eval::evaluate(data.episodes, pairs, data.objects, options);
      char line[160];
      std::snprintf(line, sizeof(line), "precision %.3f, recall %.3f, %.1f s, %.0f MiB\n",
                    r.evaluation.precision, r.evaluation.recall, r.seconds, r.peak_rss_mib);
      std::cerr << line;
      results.push_back(std::move(r));
    }
  }
  const std::string markdown = eval::comparisonMarkdown(results, study.target_precision);
  io::writeFileAtomically(root / "comparison.md", markdown);
  io::writeFileAtomically(root / "comparison.csv", eval::comparisonCsv(results));
  io::writeFileAtomically(root / "comparison.json",
                          eval::comparisonJson(results, study.target_precision));
  std::vector<std::string> chart_files;
  for (const auto& [name, chart] : eval::comparisonCharts(results)) {
    eval::writeChartPng(root / name, chart);
    chart_files.push_back(name);
  }
  staged.commit();
  std::ostringstream out;
  out << markdown << "\nwrote " << (args.out / "comparison.md").string()
      << ", comparison.csv, comparison.json\ncharts:";
  for (const auto& f : chart_files) out << " " << (args.out / f).string();
  out << "\n";
  for (const auto& d : study.datasets) {
    if (d.preset.empty()) continue;
    out << "simulated " << d.name << ": " << (args.out / "data" / d.name).string()
        << "/ (bird's-eye plot of each home: HOME/home.png)\n";
  }
  out << "runs (pairs.csv, positives.jsonl for SSL data loaders, groups.csv; log beside each as "
         "RUN.log):\n";
  for (const auto& r : results) {
    out << "  " << (args.out / "runs" / r.setting.id()).string() << "/";
    if (args.maps && r.setting.method == "voxel") {
      out << " (maps/EPISODE/map.bt for octovis, voxels.ply, voxels.png)";
    }
    out << "\n";
  }
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerCompare(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Run every miner on the same data, evaluate each, and write a side-by-side study");
  sub->add_option("dataset", args->dataset,
                  "dataset folder, or a simulator preset to generate (tiny, demo, paper)");
  sub->add_option("--out", args->out, "output folder")->required();
  sub->add_option("--config", args->config,
                  "YAML study file: datasets and grid (flags override it)")
      ->check(CLI::ExistingFile);
  sub->add_option("--methods", args->methods, "comma-separated (default polygon,voxel)");
  sub->add_option("--max-depths", args->max_depths,
                  "max depths, m: a list (0.5,0.7) or START:STOP:STEP (0.5:1.0:0.1); default 0.7");
  sub->add_option("--voxel-sizes", args->voxel_sizes,
                  "voxel edges, m, for the voxel miner: a list or range (default 0.02)");
  sub->add_option("--carve", args->carve, "voxel carving: on (default), off or both");
  sub->add_option("--clutter", args->clutter,
                  "presets: comma-separated clutter levels (sparse, normal, cluttered, mixed)");
  sub->add_option("--seed", args->seed, "presets: random seed");
  sub->add_option("--homes", args->homes, "presets: number of homes");
  sub->add_option("--mine-config", args->mine_config,
                  "YAML options of voxmatch mine for every run (floor height, slab, ...)")
      ->check(CLI::ExistingFile);
  sub->add_option("--target-precision", args->target_precision,
                  "precision of the high-precision operating point (default 0.95)");
  sub->add_option("--threads", args->threads, "worker threads of each run (0: every core)")
      ->capture_default_str();
  sub->add_flag("--maps", args->maps, "keep the voxel runs' map files (maps/EPISODE/...)");
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->callback([args, &runner] { runner = [args] { return runCompare(*args); }; });
}

}  // namespace voxmatch::cli
