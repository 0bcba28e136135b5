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
#include "scale_out.hpp"
#include "voxmatch/core/error.hpp"
#include "voxmatch/core/in_order.hpp"
#include "voxmatch/core/progress.hpp"
#include "voxmatch/core/threads.hpp"
#include "voxmatch/dist/assignment.hpp"
#include "voxmatch/dist/cluster.hpp"
#include "voxmatch/dist/spool.hpp"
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
  std::map<std::size_t, std::size_t> positives;  ///< positives of a detection → detections
  std::size_t detections = 0;
};

std::string pack(const MinedEpisode& m) {
  dist::Packer p;
  p.str(m.text.pairs_csv);
  p.str(m.text.positives_jsonl);
  p.str(m.text.groups_csv);
  p.u64(m.statistics.incidences);
  p.u64(m.statistics.voxels);
  p.u64(m.statistics.carved_voxels);
  p.u64(m.pairs);
  p.u64(m.detections);
  p.u64(m.positives.size());
  for (const auto& [value, count] : m.positives) {
    p.u64(value);
    p.u64(count);
  }
  return p.take();
}

MinedEpisode unpack(std::string_view bytes) {
  dist::Unpacker u(bytes);
  MinedEpisode m;
  m.text.pairs_csv = u.str();
  m.text.positives_jsonl = u.str();
  m.text.groups_csv = u.str();
  m.statistics.incidences = u.u64();
  m.statistics.voxels = u.u64();
  m.statistics.carved_voxels = u.u64();
  m.pairs = u.u64();
  m.detections = u.u64();
  const std::uint64_t n = u.u64();
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::uint64_t value = u.u64();
    m.positives[value] = u.u64();
  }
  return m;
}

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

// Reads, mines and formats one session folder; writes its maps into `out/maps/EPISODE` when
// `maps`. `at_once`: the episodes this process mines at the same time (the memory budget's
// share).
MinedEpisode mineEpisode(const MineJob& job, const mining::Miner& miner,
                         const std::filesystem::path& folder, const std::filesystem::path& out,
                         bool maps, std::size_t at_once) {
  const Episode episode = io::readSession(folder, job.read);
  mining::EpisodeMining result = [&] {
    try {
      mining::MineRequest request;
      request.with_map = maps;
      request.max_bytes = mining::checkEpisodeBudget(miner, episode, job.max_memory_bytes, at_once);
      return miner.mine(episode, request);
    } catch (const DataError& e) {
      // The miners name an episode whose poses they cannot use: name its trajectory instead.
      if (e.file() == episode.id()) {
        throw DataError(folder / "trajectory.txt", 0, e.message(), e.value());
      }
      throw;
    }
  }();
  mining::PairSet set;
  set.method = miner.name();
  set.extra_column = miner.extraColumn();
  set.episodes = {episode.id()};
  set.pairs = std::move(result.pairs);
  set.normalize();
  if (maps) {
    // Simulated homes carry scene.json: the bird's-eye picture then shows the true objects.
    const auto scene_file = folder / "scene.json";
    const std::optional<sim::Scene> scene = std::filesystem::exists(scene_file)
                                                ? std::optional(sim::readSceneJson(scene_file))
                                                : std::nullopt;
    const auto map_folder = out / "maps" / episode.id();
    std::filesystem::create_directories(map_folder);
    mining::writeVoxelMap(map_folder, episode, set.pairs, *result.map, *result.tree,
                          job.options.voxel.voxel_size_m, scene ? &*scene : nullptr);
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
    ++mined.positives[it == count.end() ? 0 : it->second];
  }
  mined.detections = episode.detections().size();
  return mined;
}

// What the summary reports, summed over the episodes.
struct MineTotals {
  std::size_t episodes = 0;
  std::size_t detections = 0;
  std::size_t pairs = 0;
  std::map<std::size_t, std::size_t> positives;
  mining::MiningStatistics statistics;

  void add(const MinedEpisode& mined) {
    ++episodes;
    statistics += mined.statistics;
    pairs += mined.pairs;
    detections += mined.detections;
    for (const auto& [value, count] : mined.positives) positives[value] += count;
  }
};

std::string summary(const MineJob& job, const MineTotals& t, double seconds, double mining_seconds,
                    bool maps) {
  const mining::MiningOptions& options = job.options;
  const std::size_t without = t.positives.count(0) ? t.positives.at(0) : 0;
  const std::size_t with_positive = t.detections - without;
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "mined " << t.episodes << " episode" << (t.episodes == 1 ? "" : "s") << " with "
      << options.method << " matching (max depth " << options.maxDepth() << " m): " << t.detections
      << " detections, " << t.pairs << " pairs, " << with_positive
      << " detections with >= 1 positive ("
      << (t.detections > 0
              ? 100.0 * static_cast<double>(with_positive) / static_cast<double>(t.detections)
              : 0.0)
      << " %), median " << median(t.positives, t.detections) << " positives per detection, in "
      << seconds << " s\n";
  if (options.method == "voxel") {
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
    const auto incidences = static_cast<double>(t.statistics.incidences);
    out << "voxels: " << count(incidences) << " incidences ("
        << count(mining_seconds > 0 ? incidences / mining_seconds : 0.0) << "/s while mining), "
        << count(static_cast<double>(t.statistics.voxels)) << " distinct voxels, "
        << count(static_cast<double>(t.statistics.carved_voxels))
        << " carved or below the threshold\n";
  }
  out << "wrote " << (job.report_as.value_or(job.out) / "pairs.csv").string()
      << ", positives.jsonl, groups.csv, run.yaml"
      << (maps ? ", and maps/EPISODE/map.bt, voxels.ply, voxels.png" : "") << "\n";
  return out.str();
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// mineToFolder over the ranks of an MPI job: the episodes are shared out by size; each rank
// mines its own on its threads into a local spool; rank 0 then takes every episode's rows in
// dataset order (its own from its spool, the others' from their ranks) and writes the files.
std::string mineAcrossRanks(const MineJob& job, const mining::Miner& miner,
                            dist::Cluster& cluster) {
  namespace fs = std::filesystem;
  const bool maps = job.options.method == "voxel" && job.maps;
  const auto start = std::chrono::steady_clock::now();
  std::optional<io::StagedFolder> staged;
  cluster.agree("mine: stage the output", [&] {
    if (!cluster.root()) return;
    io::requireOutputApart(
        "--out", job.out,
        {{"the dataset", job.dataset}, {"the crop root", job.crops.value_or("")}});
    staged.emplace(job.out, job.force);
    if (maps) fs::create_directories(staged->path() / "maps");
  });
  const fs::path out = cluster.broadcast(cluster.root() ? staged->path().string() : "");
  const SessionPlan plan = planSessions(cluster, job.dataset);
  const std::vector<fs::path>& sessions = plan.sessions;
  const std::vector<int>& owner = plan.owner;
  cluster.agree("mine: see the output folder", [&] {
    if (maps && !fs::is_directory(out / "maps")) {
      throw DataError(job.out, 0,
                      "rank " + std::to_string(cluster.rank()) +
                          " cannot see the output being written: with maps, --out must be on a "
                          "file system every rank shares (or pass --no-maps)",
                      out.string());
    }
  });
  const std::vector<std::size_t> mine = dist::itemsOf(owner, cluster.rank());
  const std::size_t at_once =
      std::min(mine.size(), static_cast<std::size_t>(workerThreads(job.threads)));
  dist::Spool spool;
  ProgressBar progress("mining (rank 0 of " + std::to_string(cluster.size()) + ")", mine.size(),
                       "episode", job.progress ? ProgressStyle::kAuto : ProgressStyle::kSilent);
  const auto mining_start = std::chrono::steady_clock::now();
  cluster.agree("mine: episodes", [&](std::uint64_t& failure_key) {
    struct Outcome {
      std::string record;
      std::exception_ptr error;
    };
    forEachInOrder(
        mine.size(), job.threads,
        [&](std::size_t k) {
          Outcome o;
          try {
            o.record = pack(mineEpisode(job, miner, sessions[mine[k]], out, maps, at_once));
          } catch (...) {
            o.error = std::current_exception();
          }
          return o;
        },
        [&](std::size_t k, Outcome& o) {
          if (o.error) {
            failure_key = mine[k];  // the error a single process would meet first wins
            std::rethrow_exception(o.error);
          }
          spool.append(o.record);
          progress.advance();
        });
  });
  progress.finish();
  const double mining_seconds = secondsSince(mining_start);
  // Rank 0 writes the episodes in dataset order; a rank that cannot read its spool back sends
  // the error instead, and rank 0 goes on receiving (so that no rank waits forever) and reports
  // the first error once every record has arrived.
  std::optional<mining::MiningFilesWriter> writer;
  cluster.agree("mine: open the outputs", [&] {
    if (cluster.root()) writer.emplace(staged->path(), miner.extraColumn());
  });
  MineTotals totals;
  std::exception_ptr error;
  const auto localRecord = [&]() -> std::string {
    if (error) return "E";
    try {
      return "R" + spool.next();
    } catch (...) {
      error = std::current_exception();
      return "E" + dist::packError(error);
    }
  };
  if (cluster.root()) {
    for (std::size_t i = 0; i < sessions.size(); ++i) {
      const std::string record = owner[i] == 0 ? localRecord() : cluster.receive(owner[i]);
      if (error) continue;
      try {
        if (record.empty() || record[0] != 'R') {
          if (record.size() > 1) dist::rethrowPacked(std::string_view(record).substr(1));
          throw std::runtime_error("rank " + std::to_string(owner[i]) + " sent no episode");
        }
        const MinedEpisode mined = unpack(std::string_view(record).substr(1));
        writer->append(mined.text);
        totals.add(mined);
      } catch (...) {
        error = std::current_exception();
      }
    }
  } else {
    for (std::size_t k = 0; k < mine.size(); ++k) cluster.send(0, localRecord());
  }
  cluster.agree("mine: write the outputs", [&] {
    if (error) std::rethrow_exception(error);
    if (!cluster.root()) return;
    writer->close();
    io::writeFileAtomically(staged->path() / "run.yaml", mining::miningManifest(job.options));
    staged->commit();
  });
  return cluster.root() ? summary(job, totals, secondsSince(start), mining_seconds, maps) : "";
}

}  // namespace

std::string mineToFolder(const MineJob& job) {
  if (job.threads < 0) {
    throw OptionError("--threads", "must be >= 0 (0: every core)", std::to_string(job.threads));
  }
  const std::unique_ptr<mining::Miner> miner = job.options.makeMiner();
  job.read.validate();
  dist::Cluster& cluster = dist::Cluster::world();
  if (cluster.distributed()) return mineAcrossRanks(job, *miner, cluster);
  const bool maps = job.options.method == "voxel" && job.maps;
  io::requireOutputApart("--out", job.out,
                         {{"the dataset", job.dataset}, {"the crop root", job.crops.value_or("")}});
  io::StagedFolder staged(job.out, job.force);
  const auto start = std::chrono::steady_clock::now();
  // Streaming: each worker reads, mines and formats one episode at a time, and the episodes'
  // rows are appended in dataset order, so that memory is bounded by the episodes in flight.
  const std::vector<std::filesystem::path> sessions = io::listSessions(job.dataset);
  const std::size_t at_once =
      std::min(sessions.size(), static_cast<std::size_t>(workerThreads(job.threads)));
  if (maps) std::filesystem::create_directories(staged.path() / "maps");
  mining::MiningFilesWriter writer(staged.path(), miner->extraColumn());
  MineTotals totals;
  ProgressBar progress("mining", sessions.size(), "episode",
                       job.progress ? ProgressStyle::kAuto : ProgressStyle::kSilent);
  const auto mining_start = std::chrono::steady_clock::now();
  forEachInOrder(
      sessions.size(), job.threads,
      [&](std::size_t i) {
        return mineEpisode(job, *miner, sessions[i], staged.path(), maps, at_once);
      },
      [&](std::size_t, MinedEpisode& mined) {
        writer.append(mined.text);
        totals.add(mined);
        progress.advance();
      });
  progress.finish();
  writer.close();
  const double mining_seconds = secondsSince(mining_start);
  io::writeFileAtomically(staged.path() / "run.yaml", mining::miningManifest(job.options));
  staged.commit();
  return summary(job, totals, secondsSince(start), mining_seconds, maps);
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
