#include "voxmatch/mining/pair_set.hpp"

#include <gtest/gtest.h>

namespace voxmatch::mining {
namespace {

Pair pair(std::size_t episode, std::int64_t a, std::int64_t b, std::int64_t fa = 0,
          std::int64_t fb = 1) {
  Pair p;
  p.episode = episode;
  p.anchor = DetectionId(a);
  p.positive = DetectionId(b);
  p.anchor_frame = FrameId(fa);
  p.positive_frame = FrameId(fb);
  return p;
}

Episode episode(int detections) {
  Camera c;
  c.width_px = 100;
  c.height_px = 100;
  c.K << 50, 0, 50, 0, 50, 50, 0, 0, 1;
  std::vector<Frame> frames(2);
  frames[1].id = FrameId(1);
  frames[1].timestamp_s = 1;
  std::vector<Detection> dets;
  for (int i = 0; i < detections; ++i) {
    Detection d;
    d.id = DetectionId(10 * i);
    d.frame_id = FrameId(i % 2);
    d.box_px = {1, 1, 2, 2};
    d.label = "toy";
    dets.push_back(d);
  }
  return Episode("e", c, frames, dets);
}

TEST(PairSet, NormalizeOrdersAnchorBeforePositiveAndSorts) {
  PairSet s;
  s.pairs = {pair(1, 5, 2, 7, 8), pair(0, 9, 3), pair(0, 1, 4)};
  s.normalize();
  ASSERT_EQ(s.pairs.size(), 3u);
  EXPECT_EQ(s.pairs[0].anchor, DetectionId(1));
  EXPECT_EQ(s.pairs[1].anchor, DetectionId(3));
  EXPECT_EQ(s.pairs[1].positive, DetectionId(9));
  EXPECT_EQ(s.pairs[1].anchor_frame, FrameId(1));  // frames swap with their detections
  EXPECT_EQ(s.pairs[2].episode, 1u);
  EXPECT_EQ(s.pairs[2].anchor, DetectionId(2));
  EXPECT_EQ(s.pairs[2].anchor_frame, FrameId(8));
}

TEST(PairSet, NormalizeRejectsSelfAndDuplicatePairs) {
  PairSet s;
  s.pairs = {pair(0, 3, 3)};
  EXPECT_THROW(s.normalize(), std::invalid_argument);
  s.pairs = {pair(0, 3, 4), pair(0, 4, 3)};
  EXPECT_THROW(s.normalize(), std::invalid_argument);
}

TEST(PairSet, PairsOfEpisodeIsItsContiguousRange) {
  PairSet s;
  s.pairs = {pair(0, 1, 2), pair(2, 1, 2), pair(2, 3, 4), pair(0, 5, 6)};
  s.normalize();
  EXPECT_EQ(pairsOfEpisode(s, 0).size(), 2u);
  EXPECT_EQ(pairsOfEpisode(s, 1).size(), 0u);
  EXPECT_EQ(pairsOfEpisode(s, 2).size(), 2u);
  EXPECT_EQ(pairsOfEpisode(s, 2).front().anchor, DetectionId(1));
}

TEST(Groups, UnionFindNumbersGroupsByTheirFirstDetection) {
  const Episode e = episode(6);  // detections 0, 10, …, 50
  // 50–10 and 10–30 join {10, 30, 50}; 20–40 join {20, 40}; 0 is alone.
  const std::vector<Pair> pairs = {pair(0, 50, 10), pair(0, 10, 30), pair(0, 20, 40)};
  const auto g = groupDetections(e, pairs);
  EXPECT_EQ(g, (std::vector<std::size_t>{0, 1, 2, 1, 2, 1}));
  EXPECT_EQ(groupDetections(e, {}), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_THROW((void)groupDetections(e, std::vector<Pair>{pair(0, 10, 99)}), std::invalid_argument);
}

}  // namespace
}  // namespace voxmatch::mining
