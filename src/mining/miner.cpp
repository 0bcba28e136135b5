#include "voxmatch/mining/miner.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <mutex>

namespace voxmatch::mining {

MiningStatistics& MiningStatistics::operator+=(const MiningStatistics& other) {
  incidences += other.incidences;
  voxels += other.voxels;
  carved_voxels += other.carved_voxels;
  return *this;
}

DatasetMining mineDataset(const Miner& miner, std::span<const Episode> episodes,
                          const MiningRun& run) {
  std::vector<std::vector<Pair>> per_episode(episodes.size());
  std::vector<MiningStatistics> statistics(episodes.size());
  std::size_t done = 0;
  std::mutex mutex;
  tbb::task_arena arena(run.threads > 0 ? run.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, episodes.size(), [&](std::size_t i) {
      EpisodeMining result = miner.mine(episodes[i], run.request);
      for (Pair& p : result.pairs) p.episode = i;
      if (run.each) run.each(i, result);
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
