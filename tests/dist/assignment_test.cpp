#include "voxmatch/dist/assignment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "test_util.hpp"

namespace voxmatch::dist {
namespace {

std::vector<double> loads(const std::vector<double>& costs, const std::vector<int>& owner,
                          int ranks) {
  std::vector<double> load(static_cast<std::size_t>(ranks), 0.0);
  for (std::size_t i = 0; i < costs.size(); ++i)
    load[static_cast<std::size_t>(owner[i])] += costs[i];
  return load;
}

TEST(Assignment, HandComputedLongestFirst) {
  // Sorted: 7 (item 1), 5 (item 3), 4 (item 0), 3 (item 2), 1 (item 4). Loads after each:
  // [7,0] → [7,5] → [7,9] → [10,9] → [10,10].
  const std::vector<double> costs = {4, 7, 3, 5, 1};
  EXPECT_EQ(balancedAssignment(costs, 2), (std::vector<int>{1, 0, 0, 1, 1}));
  EXPECT_EQ(itemsOf(balancedAssignment(costs, 2), 0), (std::vector<std::size_t>{1, 2}));
  // Equal costs go round the ranks in index order.
  const std::vector<double> equal(5, 1.0);
  EXPECT_EQ(balancedAssignment(equal, 3), (std::vector<int>{0, 1, 2, 0, 1}));
  // One rank takes everything; more ranks than items leave some idle.
  EXPECT_EQ(balancedAssignment(costs, 1), (std::vector<int>(5, 0)));
  EXPECT_EQ(balancedAssignment(std::vector<double>{2, 1}, 4), (std::vector<int>{0, 1}));
  EXPECT_TRUE(balancedAssignment(std::vector<double>{}, 3).empty());
}

TEST(Assignment, BalancedWithinTheLargestItemAndDeterministic) {
  std::mt19937_64 random(7);
  std::lognormal_distribution<double> size(10.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> costs(1 + random() % 400);
    for (double& c : costs) c = size(random);
    const int ranks = 1 + static_cast<int>(random() % 16);
    const std::vector<int> owner = balancedAssignment(costs, ranks);
    ASSERT_EQ(owner.size(), costs.size());
    for (const int r : owner) {
      ASSERT_GE(r, 0);
      ASSERT_LT(r, ranks);
    }
    EXPECT_EQ(balancedAssignment(costs, ranks), owner);
    const std::vector<double> load = loads(costs, owner, ranks);
    const double total = std::accumulate(costs.begin(), costs.end(), 0.0);
    const double largest = *std::max_element(costs.begin(), costs.end());
    EXPECT_LE(*std::max_element(load.begin(), load.end()), total / ranks + largest + 1e-6);
    // Every item is on exactly one rank.
    std::size_t listed = 0;
    for (int r = 0; r < ranks; ++r) listed += itemsOf(owner, r).size();
    EXPECT_EQ(listed, costs.size());
  }
}

TEST(Assignment, RejectsBadCostsAndRanks) {
  const std::vector<double> costs = {1, 2};
  EXPECT_THROW((void)balancedAssignment(costs, 0), std::invalid_argument);
  EXPECT_THROW((void)balancedAssignment(std::vector<double>{1, -1}, 2), std::invalid_argument);
  EXPECT_THROW(
      (void)balancedAssignment(std::vector<double>{std::numeric_limits<double>::quiet_NaN()}, 2),
      std::invalid_argument);
  EXPECT_THROW(
      (void)balancedAssignment(std::vector<double>{std::numeric_limits<double>::infinity()}, 2),
      std::invalid_argument);
}

TEST(Assignment, SessionCostIsTheBytesOfItsLists) {
  test::TempDir dir;
  test::writeText(dir / "detections.csv", std::string(100, 'd'));
  test::writeText(dir / "frames.csv", std::string(20, 'f'));
  test::writeText(dir / "trajectory.txt", std::string(3, 't'));
  test::writeText(dir / "camera.yaml", std::string(1000, 'c'));
  EXPECT_EQ(sessionCost(dir.path()), 123.0);
  EXPECT_EQ(sessionCost(dir / "missing"), 0.0);
}

}  // namespace
}  // namespace voxmatch::dist
