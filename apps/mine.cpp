// voxmatch mine DATASET --out DIR --method polygon: mine positive pairs.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <octomap/OcTree.h>

#include "commands.hpp"
#include "map_output.hpp"
#include "mine_job.hpp"
#include "option_flags.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/in_order.hpp"
#include "voxmatch/core/progress.hpp"
#include "voxmatch/core/threads.hpp"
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

namespace {

// What a worker hands on for one episode: its rows of the three files, and its counts.
struct MinedEpisode {
  mining::EpisodeFilesText text;
  mining::MiningStatistics statistics;
  std::size_t pairs = 0;
  std::vector<std::size_t> positives;  ///< per detection
};

// The median of a multiset given as value → count.
double median(const std::map<std::size_t, std::size_t>& histogram, std::size_t n) {
  if (n == 0) return 0.0;
  const auto at = [&](std::size_t rank) {
    for (const auto& [value, count] : histogram) {
      if (rank < count) return static_cast<double>(value);
      rank -= count;
    }
    return 0.0;
  };
  return n % 2 == 1 ? at(n / 2) : 0.5 * (at(n / 2 - 1) + at(n / 2));
}

}  // namespace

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
  io::ReadOptions read = job.read;
  read.validate();
  io::StagedFolder staged(job.out, job.force);
  const auto start = std::chrono::steady_clock::now();
  // Streaming: each worker reads, mines and formats one episode at a time, and the episodes'
  // rows are appended in dataset order, so that memory is bounded by the episodes in flight.
  const std::vector<std::filesystem::path> sessions = io::listSessions(job.dataset);
  const std::size_t at_once =
      std::min(sessions.size(), static_cast<std::size_t>(workerThreads(job.threads)));
  if (maps) std::filesystem::create_directories(staged.path() / "maps");
  mining::MiningFilesWriter writer(staged.path(), miner->extraColumn());
  std::size_t detections = 0;
  std::size_t pair_count = 0;
  std::map<std::size_t, std::size_t> positives_histogram;
  mining::MiningStatistics statistics;
  const auto produce = [&](std::size_t i) {
    const std::filesystem::path& folder = sessions[i];
    const Episode episode = io::readSession(folder, read);
    mining::EpisodeMining result = [&] {
      try {
        mining::MineRequest request;
        request.with_map = maps;
        request.max_bytes =
            mining::checkEpisodeBudget(*miner, episode, job.max_memory_bytes, at_once);
        return miner->mine(episode, request);
      } catch (const DataError& e) {
        // The miners name an episode whose poses they cannot use: name its trajectory instead.
        if (e.file() == episode.id()) {
          throw DataError(folder / "trajectory.txt", 0, e.message(), e.value());
        }
        throw;
      }
    }();
    mining::PairSet set;
    set.method = miner->name();
    set.extra_column = miner->extraColumn();
    set.episodes = {episode.id()};
    set.pairs = std::move(result.pairs);
    set.normalize();
    if (maps) {
      // Simulated homes carry scene.json: the bird's-eye picture then shows the true objects.
      const auto scene_file = folder / "scene.json";
      const std::optional<sim::Scene> scene = std::filesystem::exists(scene_file)
                                                  ? std::optional(sim::readSceneJson(scene_file))
                                                  : std::nullopt;
      const auto map_folder = staged.path() / "maps" / episode.id();
      std::filesystem::create_directories(map_folder);
      mining::writeVoxelMap(map_folder, episode, set.pairs, *result.map, *result.tree,
                            options.voxel.voxel_size_m, scene ? &*scene : nullptr);
    }
    const std::filesystem::path crop_folder = job.crops ? *job.crops / episode.id() : folder;
    const io::CropIndex crops = io::CropIndex::scan({&episode, 1}, {&crop_folder, 1});
    MinedEpisode mined;
    mined.text = mining::formatEpisodeFiles(episode, set, &crops);
    mined.statistics = result.statistics;
    mined.pairs = set.pairs.size();
    std::unordered_map<DetectionId, std::size_t> count;
    for (const mining::Pair& p : set.pairs) {
      ++count[p.anchor];
      ++count[p.positive];
    }
    for (const Detection& d : episode.detections()) {
      const auto it = count.find(d.id);
      mined.positives.push_back(it == count.end() ? 0 : it->second);
    }
    return mined;
  };
  ProgressBar progress("mining", sessions.size(), "episode",
                       job.progress ? ProgressStyle::kAuto : ProgressStyle::kSilent);
  const auto consume = [&](std::size_t, MinedEpisode& mined) {
    writer.append(mined.text);
    statistics += mined.statistics;
    pair_count += mined.pairs;
    detections += mined.positives.size();
    for (const std::size_t n : mined.positives) ++positives_histogram[n];
    progress.advance();
  };
  const auto mining_start = std::chrono::steady_clock::now();
  forEachInOrder(sessions.size(), job.threads, produce, consume);
  progress.finish();
  writer.close();
  const double mining_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - mining_start).count();
  io::writeFileAtomically(staged.path() / "run.yaml", mining::miningManifest(options));
  staged.commit();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::size_t without = positives_histogram.count(0) ? positives_histogram.at(0) : 0;
  const std::size_t with_positive = detections - without;
  const std::size_t episodes = sessions.size();
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "mined " << episodes << " episode" << (episodes == 1 ? "" : "s") << " with "
      << options.method << " matching (max depth " << options.maxDepth() << " m): " << detections
      << " detections, " << pair_count << " pairs, " << with_positive
      << " detections with >= 1 positive ("
      << (detections > 0
              ? 100.0 * static_cast<double>(with_positive) / static_cast<double>(detections)
              : 0.0)
      << " %), median " << median(positives_histogram, detections)
      << " positives per detection, in " << seconds << " s\n";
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
    const auto incidences = static_cast<double>(statistics.incidences);
    out << "voxels: " << count(incidences) << " incidences ("
        << count(mining_seconds > 0 ? incidences / mining_seconds : 0.0) << "/s while mining), "
        << count(static_cast<double>(statistics.voxels)) << " distinct voxels, "
        << count(static_cast<double>(statistics.carved_voxels))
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
  job.progress = true;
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
