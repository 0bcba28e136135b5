// voxmatch compare DATASET --out DIR: every miner on identical input, evaluated side by side,
// optionally over a grid of settings; comparison.md/.csv/.json and PNG charts.
//
// Each run mines as `voxmatch mine` does (mineToFolder), timed and with the resident-memory
// peak reset before it; its pairs are then read back and scored as `voxmatch evaluate` does
// (scoreShare). Under an MPI launcher both are shared among the ranks as in those commands.

#include <unistd.h>

#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "mine_job.hpp"
#include "option_flags.hpp"
#include "scoring.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/dist/cluster.hpp"
#include "voxmatch/eval/comparison.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/dataset.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/mining_options.hpp"
#include "voxmatch/mining/pair_io.hpp"
#include "voxmatch/sim/simulator.hpp"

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
  std::string max_memory;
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
      io::OptionTable table = mining::miningOptionTable(options);
      table.readYaml(*d.mine_config);
      table.validateNamingTheFile([&] { options.validate(); });
    }
  }
  if (a.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(a.threads));
  }
  return study;
}

// The process's peak resident memory since the last reset, MiB (Linux: VmHWM of
// /proc/self/status; elsewhere the lifetime peak, getrusage).
double peakResidentMib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  }
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
}

// Returns freed memory to the system and starts a new peak at the current resident size
// (Linux: writing 5 to /proc/self/clear_refs); where that is not possible the peak is the
// lifetime one.
void resetPeakResident() {
  ::malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

// The largest of every rank's peak resident memory since the last reset, MiB, on the root.
double peakResidentMibOfRanks(const dist::Cluster& cluster) {
  double peak = 0.0;
  for (const std::string& part : cluster.gather(io::formatDouble(peakResidentMib()))) {
    if (cluster.root()) peak = std::max(peak, std::strtod(part.c_str(), nullptr));
  }
  return peak;
}

// Under an MPI launcher every rank runs this with the same arguments: each run's mining and
// scoring are shared among the ranks (mineToFolder, scoreShare), rank 0 alone simulates the
// presets and writes the study, and the output is that of one process.
int runCompare(const CompareArgs& args) {
  dist::Cluster& cluster = dist::Cluster::world();
  eval::StudyConfig study;
  double max_memory_bytes = 0.0;
  cluster.agree("compare: read the study", [&] {
    study = buildStudy(args);
    max_memory_bytes = memoryBudget(args.max_memory);
  });
  std::vector<std::vector<eval::RunSetting>> runs;
  std::size_t total = 0;
  for (const auto& d : study.datasets) {
    runs.push_back(study.grid.expand(d.name));
    total += runs.back().size();
  }
  std::optional<io::StagedFolder> staged;
  cluster.agree("compare: stage the output", [&] {
    if (!cluster.root()) return;
    std::vector<io::InputPath> inputs = {{"the --config file", args.config.value_or("")},
                                         {"the --mine-config file", args.mine_config.value_or("")}};
    for (const auto& d : study.datasets) {
      inputs.push_back({"the dataset", d.path});
      inputs.push_back({"the mine config", d.mine_config.value_or("")});
    }
    io::requireOutputApart("--out", args.out, inputs);
    staged.emplace(args.out, args.force);
    fs::create_directories(staged->path() / "runs");
  });
  const fs::path root = cluster.broadcast(cluster.root() ? staged->path().string() : "");
  std::vector<eval::RunResult> results;
  std::string markdown;
  std::vector<std::string> chart_files;
  try {
    std::size_t done = 0;
    const bool terminal = ::isatty(STDERR_FILENO) != 0;
    for (std::size_t di = 0; di < study.datasets.size(); ++di) {
      const eval::StudyDataset& d = study.datasets[di];
      fs::path folder = d.path;
      if (!d.preset.empty()) {
        // Simulated as `voxmatch simulate` would, into DIR/data/NAME, by rank 0.
        folder = root / "data" / d.name;
        cluster.agree("compare: simulate", [&] {
          if (!cluster.root()) return;
          fs::create_directories(root / "data");
          sim::SimulatorOptions simulated =
              sim::SimulatorOptions::preset(*sim::parsePreset(d.preset));
          if (d.seed) simulated.seed = *d.seed;
          if (d.homes) simulated.homes = *d.homes;
          if (d.clutter) simulated.home.clutter = *sim::parseClutterLevel(*d.clutter);
          std::cerr << "simulating " << d.name << " (" << d.preset << ")\n";
          const sim::DatasetSummary summary =
              sim::simulateDataset(simulated, folder, false, true, args.threads);
          const std::string homes =
              std::to_string(summary.homes) + (summary.homes == 1 ? " home" : " homes");
          io::writeFileAtomically(root / "data" / (d.name + ".log"),
                                  "simulated " + homes + " (" + d.preset + ", seed " +
                                      std::to_string(simulated.seed) + ") into " +
                                      (args.out / "data" / d.name).string() + ": " +
                                      std::to_string(summary.frames) + " frames, " +
                                      std::to_string(summary.detections) + " detections, " +
                                      std::to_string(summary.objects) + " objects\n");
        });
        cluster.agree("compare: see the simulated dataset", [&] {
          if (!fs::is_directory(folder)) {
            throw DataError(args.out, 0,
                            "rank " + std::to_string(cluster.rank()) +
                                " cannot see the dataset simulated into the output: with a "
                                "simulator preset, --out must be on a file system every rank "
                                "shares (or simulate first and compare the folder)",
                            folder.string());
          }
        });
      }
      // The ground truth is read first, so that a dataset that cannot be evaluated fails before
      // any mining, and again after the runs, so that it is not resident while they are measured.
      (void)readScoringShare(cluster, folder, {}, "compare");
      std::vector<eval::RunResult> mined;
      for (const eval::RunSetting& setting : runs[di]) {
        const std::string id = setting.id();
        MineJob job;
        job.dataset = folder.string();
        job.out = root / "runs" / id;
        job.report_as = args.out / "runs" / id;
        job.threads = args.threads;
        job.max_memory_bytes = max_memory_bytes;
        job.maps = args.maps;
        cluster.agree("compare: settings of a run", [&] {
          io::OptionTable table = mining::miningOptionTable(job.options);
          if (d.mine_config) table.readYaml(*d.mine_config);
          const auto set = [&](const std::string& key, const std::string& value) {
            table.set(key, value, [&](const std::string& message, const std::string& text) {
              throw OptionError(key, message, text);
            });
          };
          set("method", setting.method);
          set("max_depth_m", io::formatDouble(setting.max_depth_m));
          if (setting.voxel_size_m) set("voxel_size_m", io::formatDouble(*setting.voxel_size_m));
          if (setting.carve) set("carve", *setting.carve ? "true" : "false");
          table.validateNamingTheFile([&] { job.options.validate(); });
        });
        ++done;
        std::cerr << "[" << done << "/" << total << "] " << setting.dataset << ": "
                  << setting.variant() << ", max depth " << io::formatDouble(setting.max_depth_m)
                  << " m ... " << (terminal ? "\n" : "") << std::flush;
        // On a terminal the run's own bar shows its episodes; elsewhere the line above is all.
        job.progress = terminal;
        resetPeakResident();
        const auto start = std::chrono::steady_clock::now();
        const std::string log = mineToFolder(job);
        eval::RunResult r;
        r.setting = setting;
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        r.peak_rss_mib = peakResidentMibOfRanks(cluster);
        cluster.agree("compare: write a run's log", [&] {
          if (cluster.root()) io::writeFileAtomically(root / "runs" / (id + ".log"), log);
        });
        r.pairs_file = fs::path("runs") / id / "pairs.csv";
        char line[80];
        std::snprintf(line, sizeof(line), "%.1f s, %.0f MiB\n", r.seconds, r.peak_rss_mib);
        std::cerr << line;
        mined.push_back(std::move(r));
      }
      const ScoringShare share = readScoringShare(cluster, folder, {}, "compare");
      std::vector<fs::path> pairs_files;
      std::vector<eval::EvaluationOptions> options;
      for (const eval::RunResult& r : mined) {
        pairs_files.push_back(root / r.pairs_file);
        eval::EvaluationOptions o;
        o.max_depth_m = r.setting.max_depth_m;
        o.target_precision = study.target_precision;
        options.push_back(o);
      }
      const Scores scores = scoreShare(cluster, share, pairs_files, options, nullptr);
      if (!cluster.root()) continue;
      for (std::size_t k = 0; k < mined.size(); ++k) {
        eval::RunResult& r = mined[k];
        r.evaluation = scores.evaluations[k];
        char line[160];
        std::snprintf(line, sizeof(line), "  %s: %s, max depth %s m: precision %.3f, recall %.3f\n",
                      r.setting.dataset.c_str(), r.setting.variant().c_str(),
                      io::formatDouble(r.setting.max_depth_m).c_str(), r.evaluation.precision,
                      r.evaluation.recall);
        std::cerr << line;
        results.push_back(std::move(r));
      }
    }
    cluster.agree("compare: write the study", [&] {
      if (!cluster.root()) return;
      markdown = eval::comparisonMarkdown(results, study.target_precision);
      io::writeFileAtomically(root / "comparison.md", markdown);
      io::writeFileAtomically(root / "comparison.csv", eval::comparisonCsv(results));
      io::writeFileAtomically(root / "comparison.json",
                              eval::comparisonJson(results, study.target_precision));
      for (const auto& [name, chart] : eval::comparisonCharts(results)) {
        eval::writeChartPng(root / name, chart);
        chart_files.push_back(name);
      }
      staged->commit();
    });
  } catch (const DataError& e) {
    // The staging folder is gone once the error is printed: name the file by its place in
    // the output instead.
    const fs::path inside = e.file().lexically_relative(root);
    if (inside.empty() || *inside.begin() == "..") throw;
    throw DataError(args.out / inside, e.line(), e.message() + " (in the output, not written)",
                    e.value());
  }
  if (!cluster.root()) return kExitOk;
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
  sub->add_option("--carve", args->carve, "voxel carving: on, off (default, as mine) or both");
  sub->add_option("--clutter", args->clutter,
                  "presets: comma-separated clutter levels (sparse, normal, cluttered, mixed)");
  sub->add_option("--seed", args->seed, "presets: random seed");
  sub->add_option("--homes", args->homes, "presets: number of homes");
  sub->add_option("--mine-config", args->mine_config,
                  "YAML options of voxmatch mine for every run (floor height, slab, ...)")
      ->check(CLI::ExistingFile);
  sub->add_option("--target-precision", args->target_precision,
                  "precision of the high-precision operating point (default 0.95)");
  addMaxMemoryFlag(*sub, args->max_memory);
  sub->add_option("--threads", args->threads, "worker threads of each run (0: every core)")
      ->capture_default_str();
  sub->add_flag("--maps", args->maps, "keep the voxel runs' map files (maps/EPISODE/...)");
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->callback([args, &runner] { runner = [args] { return runCompare(*args); }; });
}

}  // namespace voxmatch::cli
