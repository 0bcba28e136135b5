#include "voxmatch/core/progress.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace voxmatch {
namespace {

TEST(ProgressBar, BarLineShowsCountRateAndTimeLeft) {
  std::ostringstream out;
  ProgressBar bar("mining", 300, "episode", ProgressStyle::kSilent, &out);
  EXPECT_EQ(bar.barLine(0, 0.0), "mining [------------------------]  0/300 episodes");
  // 150 of 300 in 10 s: 15/s, 150 more take 10 s.
  EXPECT_EQ(bar.barLine(150, 10.0),
            "mining [############------------]  150/300 episodes  15.0/s  0:10 left");
  EXPECT_EQ(bar.barLine(300, 2.0), "mining [########################]  300/300 episodes  150/s");
  // An hour or more left reads h:mm:ss.
  EXPECT_EQ(bar.barLine(1, 20.0),
            "mining [------------------------]  1/300 episodes  0.1/s  1:39:40 left");
  EXPECT_EQ(bar.summaryLine(300, 12.0), "mining: 300 episodes in 12.0 s (25.0/s)");
  EXPECT_EQ(bar.summaryLine(0, 0.0), "mining: 0 episodes in 0.0 s");
  EXPECT_EQ(bar.summaryLine(1, 0.5), "mining: 1 episode in 0.5 s (2.0/s)");
  std::ostringstream one_out;
  ProgressBar one("calibrating", 1, "round", ProgressStyle::kSilent, &one_out);
  EXPECT_EQ(one.barLine(0, 0.0), "calibrating [------------------------]  0/1 round");
}

TEST(ProgressBar, SummaryStylePrintsOneLineAtTheEnd) {
  std::ostringstream out;
  {
    ProgressBar bar("simulating", 4, "home", ProgressStyle::kSummary, &out);
    bar.advance();
    bar.advance(3);
    EXPECT_EQ(out.str(), "");
    bar.finish();
    bar.finish();
  }
  const std::string text = out.str();
  EXPECT_EQ(text.rfind("simulating: 4 homes in ", 0), 0u) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
}

TEST(ProgressBar, BarStyleRedrawsInPlaceAndEndsTheLine) {
  std::ostringstream out;
  {
    ProgressBar bar("mining", 3, "episode", ProgressStyle::kBar, &out);
    std::vector<std::thread> workers;
    for (int t = 0; t < 3; ++t) workers.emplace_back([&] { bar.advance(); });
    for (auto& w : workers) w.join();
  }  // the destructor finishes
  const std::string text = out.str();
  EXPECT_EQ(text.front(), '\r');
  EXPECT_NE(text.find("3/3 episodes"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
}

TEST(ProgressBar, SilentAndUnwindingPrintNoSummary) {
  std::ostringstream out;
  {
    ProgressBar bar("x", 2, "item", ProgressStyle::kSilent, &out);
    bar.update(2);
  }
  EXPECT_EQ(out.str(), "");
  try {
    ProgressBar bar("mining", 2, "episode", ProgressStyle::kSummary, &out);
    bar.advance();
    throw std::runtime_error("bad session");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace voxmatch
