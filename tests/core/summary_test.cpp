#include "voxmatch/core/summary.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace voxmatch {
namespace {

Camera camera() { return test::pinholeCamera(400); }

// Four frames on an L-shaped path (3 m then 4 m), 2 s long.
Episode episode(std::string id, bool truth) {
  std::vector<Frame> frames(4);
  const Eigen::Vector3d positions[4] = {{0, 0, 0}, {3, 0, 0}, {3, 4, 0}, {3, 4, 0}};
  for (int i = 0; i < 4; ++i) {
    auto& f = frames[static_cast<std::size_t>(i)];
    f.id = FrameId(i);
    f.timestamp_s = 10.0 + 0.5 * i;
    f.world_from_body.translation() = positions[i];
  }
  // Frame 0: three boxes (objects 1, 1?, 2), frame 2: one (object 1), frame 3: one FP.
  const std::int64_t frame_of[5] = {0, 0, 0, 2, 3};
  const std::int64_t object_of[5] = {1, 2, 3, 1, -1};
  std::vector<Detection> detections;
  for (int i = 0; i < 5; ++i) {
    Detection d;
    d.id = DetectionId(i);
    d.frame_id = FrameId(frame_of[i]);
    d.box_px = {1, 1, 2, 2};
    d.label = "toy";
    if (truth) d.object_id = ObjectId(object_of[i]);
    detections.push_back(d);
  }
  return Episode(std::move(id), camera(), frames, detections);
}

TEST(Summary, CountsAnEpisodeByHand) {
  const EpisodeSummary s = summarize(episode("e", true));
  EXPECT_EQ(s.episode, "e");
  EXPECT_EQ(s.frames, 4u);
  EXPECT_EQ(s.detections, 5u);
  EXPECT_DOUBLE_EQ(s.time_span_s, 1.5);
  EXPECT_DOUBLE_EQ(s.path_length_m, 7.0);
  EXPECT_DOUBLE_EQ(s.boxes_per_frame_mean, 1.25);
  EXPECT_EQ(s.boxes_per_frame_max, 3u);
  EXPECT_EQ(s.frames_with_detections, 3u);
  ASSERT_TRUE(s.ground_truth);
  EXPECT_EQ(s.ground_truth->objects, 3u);                               // 1, 2, 3
  EXPECT_DOUBLE_EQ(s.ground_truth->detections_per_object_median, 1.0);  // {2, 1, 1}
  EXPECT_EQ(s.ground_truth->detections_per_object_max, 2u);
  EXPECT_EQ(s.ground_truth->false_positive_detections, 1u);
}

TEST(Summary, NoGroundTruthWithoutObjectIds) {
  EXPECT_FALSE(summarize(episode("e", false)).ground_truth);
}

TEST(Summary, TotalSumsEpisodesAndPoolsObjects) {
  const std::vector<Episode> episodes = {episode("a", true), episode("b", true)};
  const EpisodeSummary t = summarizeTotal(episodes);
  EXPECT_EQ(t.episode, "total");
  EXPECT_EQ(t.episodes, 2u);
  EXPECT_EQ(t.frames, 8u);
  EXPECT_EQ(t.detections, 10u);
  EXPECT_DOUBLE_EQ(t.time_span_s, 3.0);
  EXPECT_DOUBLE_EQ(t.path_length_m, 14.0);
  ASSERT_TRUE(t.ground_truth);
  EXPECT_EQ(t.ground_truth->objects, 6u);  // object ids are per episode
  EXPECT_EQ(t.ground_truth->false_positive_detections, 2u);

  const std::vector<Episode> mixed = {episode("a", true), episode("b", false)};
  EXPECT_FALSE(summarizeTotal(mixed).ground_truth);
}

TEST(Summary, DetectionsPerObjectInObjectIdOrder) {
  EXPECT_EQ(detectionsPerObject(episode("e", true)), (std::vector<std::size_t>{2, 1, 1}));
  EXPECT_TRUE(detectionsPerObject(episode("e", false)).empty());
}

TEST(Summary, TotalBuiltEpisodeByEpisodeIsTheTotalOfTheEpisodes) {
  const std::vector<Episode> episodes = {episode("a", true), episode("b", true),
                                         episode("c", true)};
  SummaryTotal running;
  EXPECT_EQ(running.total().episode, "total");
  EXPECT_EQ(running.total().episodes, 0u);
  EXPECT_FALSE(running.total().ground_truth);  // nothing added: no ground truth to speak of
  for (const Episode& e : episodes) running.add(summarize(e), detectionsPerObject(e));
  const EpisodeSummary t = running.total();
  const EpisodeSummary whole = summarizeTotal(episodes);
  EXPECT_EQ(t.episodes, 3u);
  EXPECT_EQ(t.frames, whole.frames);
  EXPECT_EQ(t.detections, whole.detections);
  EXPECT_DOUBLE_EQ(t.time_span_s, 4.5);
  EXPECT_DOUBLE_EQ(t.path_length_m, 21.0);
  EXPECT_DOUBLE_EQ(t.boxes_per_frame_mean, 1.25);
  EXPECT_EQ(t.boxes_per_frame_max, 3u);
  EXPECT_EQ(t.frames_with_detections, 9u);
  ASSERT_TRUE(t.ground_truth);
  EXPECT_EQ(t.ground_truth->objects, 9u);
  // Nine objects' counts {2, 1, 1} × 3: p90 at position 7.2 of {1 ×6, 2 ×3} sorted.
  EXPECT_DOUBLE_EQ(t.ground_truth->detections_per_object_median, 1.0);
  EXPECT_DOUBLE_EQ(t.ground_truth->detections_per_object_p90, 2.0);
  EXPECT_DOUBLE_EQ(t.ground_truth->detections_per_object_p25, 1.0);
  EXPECT_EQ(t.ground_truth->false_positive_detections, 3u);
  EXPECT_DOUBLE_EQ(whole.ground_truth->detections_per_object_p90, 2.0);

  running.add(summarize(episode("d", false)), {});
  EXPECT_FALSE(running.total().ground_truth);  // one episode without ground truth
  EXPECT_EQ(running.total().episodes, 4u);
}

}  // namespace
}  // namespace voxmatch
