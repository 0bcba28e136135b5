#include "voxmatch/core/in_order.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace voxmatch {
namespace {

// Counts the results alive at once.
struct Tracked {
  static std::atomic<int> alive;
  static std::atomic<int> most;
  std::size_t value = 0;
  explicit Tracked(std::size_t v) : value(v) {
    const int now = ++alive;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
  }
  Tracked(const Tracked& other) : Tracked(other.value) {}
  Tracked(Tracked&& other) noexcept : Tracked(other.value) {}
  ~Tracked() { --alive; }
};
std::atomic<int> Tracked::alive{0};
std::atomic<int> Tracked::most{0};

TEST(ForEachInOrder, ConsumesEveryResultInOrder) {
  for (const int threads : {1, 2, 4}) {
    std::vector<std::size_t> consumed;
    forEachInOrder(
        100, threads,
        [](std::size_t i) {
          // Early items take longest, so that later ones finish first.
          std::this_thread::sleep_for(std::chrono::microseconds(i < 5 ? 2000 : 10));
          return i * i;
        },
        [&](std::size_t i, std::size_t square) {
          EXPECT_EQ(square, i * i);
          consumed.push_back(i);
        });
    ASSERT_EQ(consumed.size(), 100u);
    for (std::size_t i = 0; i < consumed.size(); ++i) EXPECT_EQ(consumed[i], i);
  }
  bool called = false;
  forEachInOrder(
      0, 2, [](std::size_t i) { return i; }, [&](std::size_t, std::size_t) { called = true; });
  EXPECT_FALSE(called);
}

TEST(ForEachInOrder, HoldsNoMoreResultsThanAllowed) {
  Tracked::most = 0;
  std::size_t sum = 0;
  forEachInOrder(
      200, 2, [](std::size_t i) { return Tracked(i); },
      [&](std::size_t, const Tracked& t) {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
        sum += t.value;
      },
      3);
  EXPECT_EQ(sum, 199u * 200u / 2u);
  EXPECT_EQ(Tracked::alive.load(), 0);
  // Three items in flight, each briefly present twice while it is handed on.
  EXPECT_LE(Tracked::most.load(), 6);
}

TEST(ForEachInOrder, TheFirstFailureInOrderIsRethrownAfterTheItemsBeforeIt) {
  for (int run = 0; run < 10; ++run) {
    std::vector<std::size_t> consumed;
    try {
      forEachInOrder(
          40, 2,
          [](std::size_t i) {
            if (i == 3) {
              std::this_thread::sleep_for(std::chrono::milliseconds(5));
              throw std::runtime_error("item 3");
            }
            if (i == 4) throw std::runtime_error("item 4");  // fails first, comes second
            return i;
          },
          [&](std::size_t i, std::size_t) { consumed.push_back(i); });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "item 3");
    }
    EXPECT_EQ(consumed, (std::vector<std::size_t>{0, 1, 2}));
  }
}

TEST(ForEachInOrder, AFailingConsumerStopsTheRun) {
  std::vector<std::size_t> consumed;
  EXPECT_THROW(forEachInOrder(
                   50, 2, [](std::size_t i) { return i; },
                   [&](std::size_t i, std::size_t) {
                     if (i == 10) throw std::invalid_argument("cannot write");
                     consumed.push_back(i);
                   }),
               std::invalid_argument);
  EXPECT_EQ(consumed.size(), 10u);
}

}  // namespace
}  // namespace voxmatch
