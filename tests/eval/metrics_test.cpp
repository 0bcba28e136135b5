#include "voxmatch/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "voxmatch/core/error.hpp"

namespace voxmatch::eval {
namespace {

// Frames at (0, 0), (0, 1), (0, 2); the camera sits on the body. Detections:
//   d0 f0 obj1 sock | d1 f1 obj1 sock | d2 f2 obj1 sock | d3 f1 obj2 shoe | d4 f2 obj2 shoe
//   d5 f2 false positive (toy)
// Truth: obj1 has 3 cross-frame pairs, obj2 has 1: 4 pairs.
Episode episode() {
  Camera c;
  c.width_px = 100;
  c.height_px = 100;
  c.K << 50, 0, 50, 0, 50, 50, 0, 0, 1;
  std::vector<Frame> frames(3);
  for (int i = 0; i < 3; ++i) {
    frames[static_cast<std::size_t>(i)].id = FrameId(i);
    frames[static_cast<std::size_t>(i)].timestamp_s = i;
    frames[static_cast<std::size_t>(i)].world_from_body.translation() = Eigen::Vector3d(0, i, 0);
  }
  const std::int64_t frame[6] = {0, 1, 2, 1, 2, 2};
  const std::int64_t object[6] = {1, 1, 1, 2, 2, -1};
  const char* label[6] = {"sock", "sock", "sock", "shoe", "shoe", "toy"};
  std::vector<Detection> dets;
  for (int i = 0; i < 6; ++i) {
    Detection d;
    d.id = DetectionId(i);
    d.frame_id = FrameId(frame[i]);
    d.box_px = {1, 1, 5, 5};
    d.label = label[i];
    d.object_id = ObjectId(object[i]);
    dets.push_back(d);
  }
  return Episode("ep", c, frames, dets);
}

mining::PairSet pairs() {
  mining::PairSet s;
  s.method = "test";
  s.episodes = {"ep"};
  const std::int64_t ends[4][2] = {{0, 1}, {1, 3}, {3, 4}, {4, 5}};
  const std::int64_t frames[6] = {0, 1, 2, 1, 2, 2};
  const double scores[4] = {0.9, 0.8, 0.7, 0.6};  // right, wrong, right, wrong
  for (int i = 0; i < 4; ++i) {
    mining::Pair p;
    p.anchor = DetectionId(ends[i][0]);
    p.positive = DetectionId(ends[i][1]);
    p.anchor_frame = FrameId(frames[ends[i][0]]);
    p.positive_frame = FrameId(frames[ends[i][1]]);
    p.score = scores[i];
    s.pairs.push_back(p);
  }
  s.normalize();
  return s;
}

// obj1 at (1, 0): 1 m from f0, √2 from f1, √5 from f2; obj2 at (5, 1).
std::map<ObjectId, io::ObjectTruth> objects() {
  return {{ObjectId(1), {"sock", {1, 0, 0}}}, {ObjectId(2), {"shoe", {5, 1, 0}}}};
}

Evaluation run(bool with_objects) {
  const std::vector<Episode> episodes = {episode()};
  std::vector<std::map<ObjectId, io::ObjectTruth>> truth(1);
  if (with_objects) truth[0] = objects();
  EvaluationOptions o;
  o.max_depth_m = 1.5;
  return evaluate(episodes, pairs(), truth, o);
}

TEST(Evaluate, PairPrecisionRecallAndF1ByHand) {
  const Evaluation e = run(false);
  EXPECT_EQ(e.pairs, 4u);
  EXPECT_EQ(e.right_pairs, 2u);
  EXPECT_EQ(e.truth_pairs, 4u);
  EXPECT_DOUBLE_EQ(e.precision, 0.5);
  EXPECT_DOUBLE_EQ(e.recall, 0.5);
  EXPECT_DOUBLE_EQ(e.f1, 0.5);
  EXPECT_FALSE(e.reachable_recall);
  EXPECT_FALSE(e.median_view_angle_deg);
}

TEST(Evaluate, AnchorsCoverageAndPurityByHand) {
  const Evaluation e = run(false);
  // d0 1/1, d1 1/2, d3 1/2, d4 1/2, d5 0/1.
  EXPECT_DOUBLE_EQ(e.anchor_precision, 0.5);
  EXPECT_DOUBLE_EQ(e.coverage, 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(e.right_coverage, 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(e.class_purity, 0.5);  // sock–sock and shoe–shoe of four
}

TEST(Evaluate, PerClassAndBalancedFiguresByHand) {
  const Evaluation e = run(false);
  ASSERT_EQ(e.per_class.size(), 3u);  // shoe, sock, toy
  const ClassMetrics& shoe = e.per_class[0];
  const ClassMetrics& sock = e.per_class[1];
  const ClassMetrics& toy = e.per_class[2];
  EXPECT_EQ(sock.label, "sock");
  EXPECT_EQ(sock.predicted, 3u);
  EXPECT_EQ(sock.right, 2u);
  EXPECT_EQ(sock.truth, 6u);
  EXPECT_DOUBLE_EQ(sock.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(sock.recall, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(shoe.precision, 0.5);
  EXPECT_DOUBLE_EQ(shoe.recall, 1.0);
  EXPECT_EQ(toy.truth, 0u);
  EXPECT_DOUBLE_EQ(toy.precision, 0.0);
  EXPECT_NEAR(e.macro_precision, (2.0 / 3.0 + 0.5 + 0.0) / 3.0, 1e-12);
  EXPECT_NEAR(e.macro_recall, (1.0 / 3.0 + 1.0) / 2.0, 1e-12);  // toy has no truth
}

TEST(Evaluate, GroupMetricsByHand) {
  const Evaluation e = run(false);
  // Groups {d0, d1, d3, d4, d5}, {d2}; objects {d0, d1, d2}, {d3, d4}, {d5}.
  EXPECT_NEAR(e.bcubed_precision, (0.4 + 0.4 + 1.0 + 0.4 + 0.4 + 0.2) / 6.0, 1e-12);
  EXPECT_NEAR(e.bcubed_recall, (2.0 / 3 + 2.0 / 3 + 1.0 / 3 + 1 + 1 + 1) / 6.0, 1e-12);
  const double f1 =
      2 * e.bcubed_precision * e.bcubed_recall / (e.bcubed_precision + e.bcubed_recall);
  EXPECT_NEAR(e.bcubed_f1, f1, 1e-12);
  EXPECT_NEAR(e.fowlkes_mallows, 2.0 / std::sqrt(10.0 * 4.0), 1e-12);
}

TEST(Evaluate, PrecisionRecallCurveAndAveragePrecisionByHand) {
  const Evaluation e = run(false);
  ASSERT_EQ(e.pr_curve.size(), 4u);
  EXPECT_DOUBLE_EQ(e.pr_curve[0].threshold, 0.9);
  EXPECT_DOUBLE_EQ(e.pr_curve[0].precision, 1.0);
  EXPECT_DOUBLE_EQ(e.pr_curve[0].recall, 0.25);
  EXPECT_DOUBLE_EQ(e.pr_curve[2].precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(e.pr_curve[3].recall, 0.5);
  EXPECT_NEAR(e.average_precision, 0.25 * 1.0 + 0.25 * 2.0 / 3.0, 1e-12);
  // Only the first threshold reaches precision 0.95; every one reaches 0.
  EXPECT_DOUBLE_EQ(e.recall_at_precision, 0.25);
  const std::vector<Episode> episodes = {episode()};
  const std::vector<std::map<ObjectId, io::ObjectTruth>> none(1);
  EvaluationOptions any;
  any.target_precision = 0.0;
  EXPECT_DOUBLE_EQ(evaluate(episodes, pairs(), none, any).recall_at_precision, 0.5);
  any.target_precision = 1.5;
  EXPECT_THROW(any.validate(), OptionError);
}

TEST(Evaluate, ReachabilityAndViewDiversityWithObjects) {
  const Evaluation e = run(true);
  // Within 1.5 m: d0 (1 m) and d1 (1.41 m) of obj1; d2 (2.24 m) and obj2 (5 m) are not.
  ASSERT_TRUE(e.reachable_truth_pairs);
  EXPECT_EQ(*e.reachable_truth_pairs, 1u);
  EXPECT_DOUBLE_EQ(*e.reachable_recall, 1.0);
  // Right pairs: d0–d1 sees obj1 45° apart; d3–d4 sees obj2 atan(1/5) apart.
  ASSERT_TRUE(e.median_view_angle_deg);
  EXPECT_NEAR(*e.median_view_angle_deg, 0.5 * (45.0 + std::atan(0.2) * 180 / M_PI), 1e-9);
  EXPECT_DOUBLE_EQ(*e.median_frame_gap, 1.0);
}

TEST(Evaluate, NoPairsGivesZerosNotNaN) {
  const std::vector<Episode> episodes = {episode()};
  mining::PairSet none;
  none.episodes = {"ep"};
  const Evaluation e =
      evaluate(episodes, none, std::vector<std::map<ObjectId, io::ObjectTruth>>(1), {});
  EXPECT_EQ(e.precision, 0.0);
  EXPECT_EQ(e.recall, 0.0);
  EXPECT_EQ(e.f1, 0.0);
  EXPECT_EQ(e.average_precision, 0.0);
  EXPECT_TRUE(e.pr_curve.empty());
  EXPECT_NEAR(e.bcubed_precision, 1.0, 1e-12);  // singletons are pure
}

TEST(Evaluate, RequiresGroundTruthAndValidOptions) {
  std::vector<Detection> dets = episode().detections();
  for (auto& d : dets) d.object_id.reset();
  const std::vector<Episode> episodes = {
      Episode("u", episode().camera(), episode().frames(), dets)};
  mining::PairSet none;
  EXPECT_THROW((void)evaluate(episodes, none, {}, {}), std::invalid_argument);
  EvaluationOptions bad;
  bad.max_depth_m = -1;
  EXPECT_THROW(bad.validate(), OptionError);
}

// Two copies of the episode (the second with its ids and labels shifted, so its classes
// differ), as a dataset of two.
std::vector<Episode> twoEpisodes() {
  const Episode a = episode();
  std::vector<Detection> dets = a.detections();
  for (Detection& d : dets) d.label += "_b";
  return {a, Episode("ep_b", a.camera(), a.frames(), dets)};
}

mining::PairSet twoEpisodePairs() {
  mining::PairSet s = pairs();
  s.episodes = {"ep", "ep_b"};
  const std::size_t n = s.pairs.size();
  for (std::size_t i = 0; i + 1 < n; ++i) {  // the second episode lacks the last pair
    mining::Pair p = s.pairs[i];
    p.episode = 1;
    p.score *= 0.5;
    s.pairs.push_back(p);
  }
  s.normalize();
  return s;
}

TEST(EvaluationTally, TalliesCombinedInOrderAreTheEvaluation) {
  const std::vector<Episode> episodes = twoEpisodes();
  const mining::PairSet set = twoEpisodePairs();
  const std::vector<std::map<ObjectId, io::ObjectTruth>> truth = {objects(), objects()};
  EvaluationOptions o;
  o.max_depth_m = 1.5;
  const Evaluation whole = evaluate(episodes, set, truth, o);
  std::vector<EvaluationTally> tallies;
  for (std::size_t e = 0; e < 2; ++e) {
    // Through bytes, as between ranks.
    tallies.push_back(unpackTally(
        packTally(tallyEpisode(episodes[e], mining::pairsOfEpisode(set, e), truth[e], o))));
  }
  const Evaluation combined = combineTallies(tallies, set.method, o);
  EXPECT_EQ(scalarMetrics(combined), scalarMetrics(whole));
  ASSERT_EQ(combined.per_class.size(), whole.per_class.size());
  EXPECT_EQ(combined.per_class.size(), 6u);  // three labels in each episode
  for (std::size_t c = 0; c < whole.per_class.size(); ++c) {
    EXPECT_EQ(combined.per_class[c].label, whole.per_class[c].label);
    EXPECT_EQ(combined.per_class[c].right, whole.per_class[c].right);
    EXPECT_EQ(combined.per_class[c].truth, whole.per_class[c].truth);
  }
  ASSERT_EQ(combined.pr_curve.size(), whole.pr_curve.size());
  for (std::size_t k = 0; k < whole.pr_curve.size(); ++k) {
    EXPECT_EQ(combined.pr_curve[k].threshold, whole.pr_curve[k].threshold);
    EXPECT_EQ(combined.pr_curve[k].precision, whole.pr_curve[k].precision);
  }
  // By hand: 7 pairs, 2 + 2 right; truth 4 per episode.
  EXPECT_EQ(whole.pairs, 7u);
  EXPECT_EQ(whole.right_pairs, 4u);
  EXPECT_DOUBLE_EQ(whole.recall, 0.5);
  // A tally packs its fields exactly.
  const EvaluationTally t = tallies[0];
  const EvaluationTally back = unpackTally(packTally(t));
  EXPECT_EQ(back.ranked, t.ranked);
  EXPECT_EQ(back.gaps, t.gaps);
  EXPECT_EQ(back.angles, t.angles);
  EXPECT_EQ(back.bcubed_p, t.bcubed_p);
  EXPECT_EQ(back.has_objects, t.has_objects);
  EXPECT_THROW((void)unpackTally(packTally(t).substr(0, 20)), std::runtime_error);
}

TEST(EvaluationTally, ReachabilityOnlyWhenEveryEpisodeHasObjects) {
  const std::vector<Episode> episodes = twoEpisodes();
  const mining::PairSet set = twoEpisodePairs();
  EvaluationOptions o;
  o.max_depth_m = 1.5;
  std::vector<EvaluationTally> tallies = {
      tallyEpisode(episodes[0], mining::pairsOfEpisode(set, 0), objects(), o),
      tallyEpisode(episodes[1], mining::pairsOfEpisode(set, 1), {}, o)};
  const Evaluation e = combineTallies(tallies, "test", o);
  EXPECT_FALSE(e.reachable_recall.has_value());
  EXPECT_FALSE(e.median_view_angle_deg.has_value());
  const std::vector<std::map<ObjectId, io::ObjectTruth>> partial = {objects(), {}};
  EXPECT_EQ(scalarMetrics(e), scalarMetrics(evaluate(episodes, set, partial, o)));
}

}  // namespace
}  // namespace voxmatch::eval
