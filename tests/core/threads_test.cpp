#include "voxmatch/core/threads.hpp"

#include <gtest/gtest.h>

namespace voxmatch {
namespace {

TEST(WorkerThreads, AsManyAsAskedUpToTheCores) {
  const int cores = workerThreads(0);
  EXPECT_GE(cores, 1);
  EXPECT_EQ(workerThreads(-3), cores);
  EXPECT_EQ(workerThreads(1), 1);
  EXPECT_EQ(workerThreads(cores), cores);
  EXPECT_EQ(workerThreads(cores + 1000), cores);
}

}  // namespace
}  // namespace voxmatch
