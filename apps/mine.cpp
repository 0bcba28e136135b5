// voxmatch mine DATASET --out DIR --method polygon: mine positive pairs.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <octomap/OcTree.h>

#include "commands.hpp"
#include "map_output.hpp"
#include "mine_job.hpp"
#include "option_flags.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/dataset.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/mining_options.hpp"
#include "voxmatch/mining/pair_io.hpp"
#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"
#include "voxmatch/sim/scene_io.hpp"

namespace voxmatch::cli {

std::string mineToFolder(const MineJob& job) {
  if (job.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(job.threads));
  }
  const mining::MiningOptions& options = job.options;
  const std::unique_ptr<mining::Miner> miner = options.makeMiner();
  const bool voxel = options.method == "voxel";
  const bool maps = voxel && job.maps;
  io::requireOutputApart("--out", job.out,
                         {{"the dataset", job.dataset}, {"the crop root", job.crops.value_or("")}});
  io::StagedFolder staged(job.out, job.force);
  const auto start = std::chrono::steady_clock::now();
  io::ReadOptions read = job.read;
  read.threads = job.threads;
  const io::Dataset dataset = io::loadDataset(job.dataset, read);
  const std::vector<Episode>& episodes = dataset.episodes;
  // Simulated homes carry scene.json: the bird's-eye picture then shows the true objects.
  // Read them all before mining so that a malformed one fails before any work is done.
  std::map<std::string, sim::Scene> scenes;
  mining::MiningRun run;
  run.threads = job.threads;
  run.max_memory_bytes = job.max_memory_bytes;
  if (maps) {
    for (const io::SessionReport& r : dataset.sessions) {
      const auto file = r.folder / "scene.json";
      if (std::filesystem::exists(file)) scenes.emplace(r.episode, sim::readSceneJson(file));
    }
    std::filesystem::create_directories(staged.path() / "maps");
    run.request.with_map = true;
    run.each = [&](std::size_t e, mining::EpisodeMining& result) {
      const auto folder = staged.path() / "maps" / episodes[e].id();
      std::filesystem::create_directories(folder);
      const auto scene = scenes.find(episodes[e].id());
      mining::writeVoxelMap(folder, episodes[e], result.pairs, *result.map, *result.tree,
                            options.voxel.voxel_size_m,
                            scene == scenes.end() ? nullptr : &scene->second);
    };
  }
  if (job.progress) {
    run.progress = [](std::size_t done, std::size_t total) {
      std::cerr << "\rmining episodes: " << done << "/" << total << std::flush;
    };
  }
  const auto mining_start = std::chrono::steady_clock::now();
  const mining::DatasetMining mined = [&] {
    try {
      return mining::mineDataset(*miner, episodes, run);
    } catch (const DataError& e) {
      // The miners name an episode whose poses they cannot use: name its trajectory instead.
      for (const io::SessionReport& r : dataset.sessions) {
        if (e.file() == r.episode) {
          throw DataError(r.folder / "trajectory.txt", 0, e.message(), e.value());
        }
      }
      throw;
    }
  }();
  if (job.progress) std::cerr << "\n";
  const mining::PairSet& pairs = mined.pairs;
  const double mining_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - mining_start).count();
  std::vector<std::filesystem::path> crop_folders;
  for (const io::SessionReport& r : dataset.sessions) {
    crop_folders.push_back(job.crops ? *job.crops / r.episode : r.folder);
  }
  const io::CropIndex crops = io::CropIndex::scan(episodes, crop_folders);
  mining::writeMiningFiles(staged.path(), episodes, pairs, &crops);
  io::writeFileAtomically(staged.path() / "run.yaml", mining::miningManifest(options));
  staged.commit();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::size_t detections = 0;
  std::vector<std::size_t> positives;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    std::unordered_map<DetectionId, std::size_t> count;
    for (const auto& p : mining::pairsOfEpisode(pairs, e)) {
      ++count[p.anchor];
      ++count[p.positive];
    }
    for (const Detection& d : episodes[e].detections()) {
      ++detections;
      const auto it = count.find(d.id);
      positives.push_back(it == count.end() ? 0 : it->second);
    }
  }
  const std::size_t with_positive = static_cast<std::size_t>(
      std::count_if(positives.begin(), positives.end(), [](std::size_t n) { return n > 0; }));
  std::sort(positives.begin(), positives.end());
  const double median = positives.empty() ? 0.0
                        : positives.size() % 2 == 1
                            ? static_cast<double>(positives[positives.size() / 2])
                            : 0.5 * static_cast<double>(positives[positives.size() / 2 - 1] +
                                                        positives[positives.size() / 2]);
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "mined " << episodes.size() << " episode" << (episodes.size() == 1 ? "" : "s") << " with "
      << options.method << " matching (max depth " << options.maxDepth() << " m): " << detections
      << " detections, " << pairs.pairs.size() << " pairs, " << with_positive
      << " detections with >= 1 positive ("
      << (detections > 0
              ? 100.0 * static_cast<double>(with_positive) / static_cast<double>(detections)
              : 0.0)
      << " %), median " << median << " positives per detection, in " << seconds << " s\n";
  if (voxel) {
    const auto count = [](double n) {
      char text[32];
      if (n >= 1e6) {
        std::snprintf(text, sizeof(text), "%.1f M", n / 1e6);
      } else if (n >= 1e4) {
        std::snprintf(text, sizeof(text), "%.0f k", n / 1e3);
      } else {
        std::snprintf(text, sizeof(text), "%.0f", n);
      }
      return std::string(text);
    };
    const auto incidences = static_cast<double>(mined.statistics.incidences);
    out << "voxels: " << count(incidences) << " incidences ("
        << count(mining_seconds > 0 ? incidences / mining_seconds : 0.0) << "/s while mining), "
        << count(static_cast<double>(mined.statistics.voxels)) << " distinct voxels, "
        << count(static_cast<double>(mined.statistics.carved_voxels))
        << " carved or below the threshold\n";
  }
  out << "wrote " << (job.report_as.value_or(job.out) / "pairs.csv").string()
      << ", positives.jsonl, groups.csv, run.yaml"
      << (maps ? ", and maps/EPISODE/map.bt, voxels.ply, voxels.png" : "") << "\n";
  return out.str();
}

namespace {

struct MineArgs {
  MineJob job;
  std::string max_memory;
  std::optional<std::filesystem::path> config;
  OptionFlags options;
  bool no_maps = false;
};

// Options: the YAML config (mining_options.hpp) first, then the flags.
int runMine(const MineArgs& args) {
  MineJob job = args.job;
  io::requireOutputApart("--out", job.out, {{"the --config file", args.config.value_or("")}});
  io::OptionTable table = mining::miningOptionTable(job.options);
  if (args.config) table.readYaml(*args.config);
  applyOptionFlags(args.options, table);
  table.validateNamingTheFile([&] { job.options.validate(); });
  job.max_memory_bytes = memoryBudget(args.max_memory);
  job.maps = !args.no_maps;
  job.progress = ::isatty(STDERR_FILENO) != 0;
  std::cout << mineToFolder(job);
  return kExitOk;
}

}  // namespace

void registerMine(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<MineArgs>();
  CLI::App* sub = app.add_subcommand(
      "mine", "Mine positive pairs of detections (pairs.csv, positives.jsonl, groups.csv)");
  sub->add_option("dataset", args->job.dataset, "session folder, or folder of session folders")
      ->required();
  sub->add_option("--out", args->job.out, "output folder")->required();
  sub->add_option("--config", args->config, "YAML file with the options below (flags override it)")
      ->check(CLI::ExistingFile);
  mining::MiningOptions defaults;
  addOptionFlags(*sub, mining::miningOptionTable(defaults), args->options);
  sub->add_option("--crops", args->job.crops,
                  "crop root written by `voxmatch crops` (default: the sessions' own crops/)")
      ->check(CLI::ExistingDirectory);
  sub->add_flag("--no-maps", args->no_maps, "voxel: skip maps/EPISODE/map.bt and voxels.ply");
  sub->add_option("--threads", args->job.threads, "worker threads (0: every core)")
      ->capture_default_str();
  addMaxMemoryFlag(*sub, args->max_memory);
  sub->add_flag("--drop-frames-outside-trajectory", args->job.read.drop_frames_outside_trajectory,
                "drop (and count) frames outside the trajectory's time span instead of failing");
  sub->add_flag("--force", args->job.force, "replace an existing output folder");
  sub->callback([args, &runner] { runner = [args] { return runMine(*args); }; });
}

}  // namespace voxmatch::cli
