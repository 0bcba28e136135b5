#include "voxmatch/mining/miner.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <numeric>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/threads.hpp"

namespace voxmatch::mining {

MiningStatistics& MiningStatistics::operator+=(const MiningStatistics& other) {
  incidences += other.incidences;
  voxels += other.voxels;
  carved_voxels += other.carved_voxels;
  return *this;
}

namespace {

std::string formatBytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 5) {
    bytes /= 1024.0;
    ++u;
  }
  char text[32];
  std::snprintf(text, sizeof(text), u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return text;
}

// The refusal of a run whose `at_once` episodes in flight would take `bytes`, `worst` (its
// largest episode) alone `worst_bytes`.
OptionError overBudget(std::size_t at_once, double bytes, const Episode& worst, double worst_bytes,
                       double budget_bytes) {
  return OptionError("max_memory",
                     "mining " + std::to_string(at_once) + " episode" + (at_once == 1 ? "" : "s") +
                         " at a time would take about " + formatBytes(bytes) + " (episode " +
                         worst.id() + " alone " + formatBytes(worst_bytes) +
                         "), more than the budget; change the options that make the work grow "
                         "(voxel_size_m, max_depth_m, floor_contact, floor_slab), use fewer "
                         "threads, or raise the budget",
                     formatBytes(budget_bytes));
}

}  // namespace

double checkEpisodeBudget(const Miner& miner, const Episode& episode, double budget_bytes,
                          std::size_t at_once) {
  if (!(budget_bytes > 0.0)) return 0.0;
  at_once = std::max<std::size_t>(at_once, 1);
  const double share = budget_bytes / static_cast<double>(at_once);
  const double bytes = miner.estimateBytes(episode);
  if (bytes > share) {
    throw overBudget(at_once, bytes * static_cast<double>(at_once), episode, bytes, budget_bytes);
  }
  return share;
}

DatasetMining mineDataset(const Miner& miner, std::span<const Episode> episodes,
                          const MiningRun& run) {
  std::vector<std::vector<Pair>> per_episode(episodes.size());
  std::vector<MiningStatistics> statistics(episodes.size());
  std::size_t done = 0;
  std::mutex mutex;
  const int threads = workerThreads(run.threads);
  tbb::task_arena arena(threads);
  MineRequest request;  // pairs and statistics alone: maps are not kept
  if (run.max_memory_bytes > 0.0 && !episodes.empty()) {
    // The largest episodes that can be in flight together must fit, before any work.
    std::vector<double> bytes(episodes.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, episodes.size(),
                        [&](std::size_t i) { bytes[i] = miner.estimateBytes(episodes[i]); });
    });
    const std::size_t largest_at_once =
        std::min(episodes.size(), static_cast<std::size_t>(threads));
    std::vector<std::size_t> order(episodes.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(largest_at_once),
                      order.end(), [&](std::size_t a, std::size_t b) {
                        return bytes[a] != bytes[b] ? bytes[a] > bytes[b] : a < b;
                      });
    double peak = 0.0;
    for (std::size_t r = 0; r < largest_at_once; ++r) peak += bytes[order[r]];
    if (peak > run.max_memory_bytes) {
      const std::size_t worst = order.front();
      throw overBudget(largest_at_once, peak, episodes[worst], bytes[worst], run.max_memory_bytes);
    }
    request.max_bytes = run.max_memory_bytes / static_cast<double>(largest_at_once);
  }
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, episodes.size(), [&](std::size_t i) {
      EpisodeMining result = miner.mine(episodes[i], request);
      for (Pair& p : result.pairs) p.episode = i;
      const std::lock_guard<std::mutex> lock(mutex);
      per_episode[i] = std::move(result.pairs);
      statistics[i] = result.statistics;
      ++done;
      if (run.progress) run.progress(done, episodes.size());
    });
  });
  DatasetMining out;
  PairSet& set = out.pairs;
  set.method = miner.name();
  set.extra_column = miner.extraColumn();
  for (const Episode& e : episodes) set.episodes.push_back(e.id());
  for (auto& pairs : per_episode) set.pairs.insert(set.pairs.end(), pairs.begin(), pairs.end());
  set.normalize();
  for (const MiningStatistics& s : statistics) out.statistics += s;
  return out;
}

PairSet mineDataset(const Miner& miner, std::span<const Episode> episodes, int threads,
                    const std::function<void(std::size_t, std::size_t)>& progress) {
  MiningRun run;
  run.threads = threads;
  run.progress = progress;
  return mineDataset(miner, episodes, run).pairs;
}

}  // namespace voxmatch::mining
