#include "voxmatch/mining/miner.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <mutex>

namespace voxmatch::mining {

PairSet mineDataset(const Miner& miner, std::span<const Episode> episodes, int threads,
                    const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<std::vector<Pair>> per_episode(episodes.size());
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, episodes.size(), [&](std::size_t i) {
      per_episode[i] = miner.mineEpisode(episodes[i]);
      for (Pair& p : per_episode[i]) p.episode = i;
      const std::size_t finished = ++done;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(finished, episodes.size());
      }
    });
  });
  PairSet set;
  set.method = miner.name();
  set.extra_column = miner.extraColumn();
  for (const Episode& e : episodes) set.episodes.push_back(e.id());
  for (auto& pairs : per_episode) set.pairs.insert(set.pairs.end(), pairs.begin(), pairs.end());
  set.normalize();
  return set;
}

}  // namespace voxmatch::mining
