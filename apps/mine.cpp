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
#include "option_flags.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/mining/mining_options.hpp"
#include "voxmatch/mining/pair_io.hpp"
#include "voxmatch/mining/polygon_miner.hpp"
#include "voxmatch/mining/voxel_miner.hpp"
#include "voxmatch/sim/scene_io.hpp"

namespace voxmatch::cli {

namespace {

struct MineArgs {
  std::string dataset;
  std::filesystem::path out;
  std::optional<std::filesystem::path> config;
  OptionFlags options;
  bool no_maps = false;
  int threads = 0;
  bool force = false;
  io::ReadOptions read;
};

// Options: the YAML config (mining_options.hpp) first, then the flags.
int runMine(const MineArgs& args) {
  mining::MiningOptions options;
  io::OptionTable table = mining::miningOptionTable(options);
  if (args.config) table.readYaml(*args.config);
  applyOptionFlags(args.options, table);
  if (args.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(args.threads));
  }
  const std::unique_ptr<mining::Miner> chosen = options.makeMiner();
  auto* voxel_miner = dynamic_cast<mining::VoxelMiner*>(chosen.get());
  const std::string& method = options.method;
  const mining::VoxelMinerOptions& voxel = options.voxel;
  const mining::Miner& miner = *chosen;
  const double max_depth = options.maxDepth();
  io::StagedFolder staged(args.out, args.force);
  const auto start = std::chrono::steady_clock::now();
  std::vector<io::SessionReport> reports;
  const std::vector<Episode> episodes = io::readDataset(args.dataset, args.read, &reports);
  if (voxel_miner && !args.no_maps) {
    // Simulated homes carry scene.json: the bird's-eye picture then shows the true objects.
    // Read them all before mining so that a malformed one fails before any work is done.
    auto scenes = std::make_shared<std::map<std::string, sim::Scene>>();
    for (const io::SessionReport& r : reports) {
      const auto file = r.folder / "scene.json";
      if (std::filesystem::exists(file)) scenes->emplace(r.episode, sim::readSceneJson(file));
    }
    const auto maps = staged.path() / "maps";
    std::filesystem::create_directories(maps);
    voxel_miner->setMapSink([maps, scenes, size = voxel.voxel_size_m](
                                const Episode& e, std::span<const mining::Pair> pairs,
                                const mining::CarvedMap& map, octomap::OcTree& tree) {
      const auto folder = maps / e.id();
      std::filesystem::create_directories(folder);
      const auto scene = scenes->find(e.id());
      mining::writeVoxelMap(folder, e, pairs, map, tree, size,
                            scene == scenes->end() ? nullptr : &scene->second);
    });
  }
  const bool show_progress = ::isatty(STDERR_FILENO) != 0;
  const auto mining_start = std::chrono::steady_clock::now();
  const mining::PairSet pairs =
      mining::mineDataset(miner, episodes, args.threads, [&](std::size_t done, std::size_t total) {
        if (show_progress) std::cerr << "\rmining episodes: " << done << "/" << total << std::flush;
      });
  if (show_progress) std::cerr << "\n";
  const double mining_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - mining_start).count();
  mining::writeMiningFiles(staged.path(), episodes, pairs);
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
      << method << " matching (max depth " << max_depth << " m): " << detections << " detections, "
      << pairs.pairs.size() << " pairs, " << with_positive << " detections with >= 1 positive ("
      << (detections > 0
              ? 100.0 * static_cast<double>(with_positive) / static_cast<double>(detections)
              : 0.0)
      << " %), median " << median << " positives per detection, in " << seconds << " s\n";
  if (voxel_miner) {
    const auto totals = voxel_miner->totals();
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
    const auto incidences = static_cast<double>(totals.incidences);
    out << "voxels: " << count(incidences) << " incidences ("
        << count(mining_seconds > 0 ? incidences / mining_seconds : 0.0) << "/s while mining), "
        << count(static_cast<double>(totals.voxels)) << " distinct voxels, "
        << count(static_cast<double>(totals.carved_voxels)) << " carved or below the threshold\n";
  }
  out << "wrote " << (args.out / "pairs.csv").string() << ", positives.jsonl, groups.csv, run.yaml"
      << (voxel_miner && !args.no_maps ? ", and maps/EPISODE/map.bt, voxels.ply, voxels.png" : "")
      << "\n";
  std::cout << out.str();
  return kExitOk;
}

}  // namespace

void registerMine(CLI::App& app, Runner& runner) {
  auto args = std::make_shared<MineArgs>();
  CLI::App* sub = app.add_subcommand(
      "mine", "Mine positive pairs of detections (pairs.csv, positives.jsonl, groups.csv)");
  sub->add_option("dataset", args->dataset, "session folder, or folder of session folders")
      ->required();
  sub->add_option("--out", args->out, "output folder")->required();
  sub->add_option("--config", args->config, "YAML file with the options below (flags override it)")
      ->check(CLI::ExistingFile);
  mining::MiningOptions defaults;
  addOptionFlags(*sub, mining::miningOptionTable(defaults), args->options);
  sub->add_flag("--no-maps", args->no_maps, "voxel: skip maps/EPISODE/map.bt and voxels.ply");
  sub->add_option("--threads", args->threads, "worker threads (0: every core)")
      ->capture_default_str();
  sub->add_flag("--drop-frames-outside-trajectory", args->read.drop_frames_outside_trajectory,
                "drop (and count) frames outside the trajectory's time span instead of failing");
  sub->add_flag("--force", args->force, "replace an existing output folder");
  sub->callback([args, &runner] { runner = [args] { return runMine(*args); }; });
}

}  // namespace voxmatch::cli
