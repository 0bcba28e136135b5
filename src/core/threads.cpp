#include "voxmatch/core/threads.hpp"

#include <tbb/info.h>

#include <algorithm>

namespace voxmatch {

int workerThreads(int requested) {
  const int cores = std::max(1, tbb::info::default_concurrency());
  return requested > 0 ? std::min(requested, cores) : cores;
}

}  // namespace voxmatch
