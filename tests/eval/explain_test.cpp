#include "voxmatch/eval/explain.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/transform.hpp"

namespace voxmatch::eval {
namespace {

// A pinhole camera 10 cm up on the body, looking along body x; frame 0 at the origin facing
// +x, frame 1 at (0, 1) facing +x.
Camera camera() { return test::forwardCamera(320, 0.1); }

io::ObjectTruth at(double x, double y) { return {"toy", Eigen::Vector3d(x, y, 0.1)}; }

// The image box of everything within 5 cm of a centre, seen from a frame.
Box boxAround(const Episode& e, std::size_t frame, const Eigen::Vector3d& centre) {
  const Eigen::Isometry3d camera_from_world = e.worldFromCamera(e.frames()[frame]).inverse();
  Box b{1e9, 1e9, -1e9, -1e9};
  for (const double dx : {-0.05, 0.05}) {
    for (const double dy : {-0.05, 0.05}) {
      for (const double dz : {-0.05, 0.05}) {
        const auto p =
            *e.camera().project(camera_from_world * (centre + Eigen::Vector3d(dx, dy, dz)));
        b = {std::min(b.x_min, p.x()), std::min(b.y_min, p.y()), std::max(b.x_max, p.x()),
             std::max(b.y_max, p.y())};
      }
    }
  }
  return b;
}

TEST(ExplainFalsePairs, EachWrongPairGoesToItsCause) {
  // Objects: 0 at (1, 0); 1 at (1.5, 0), behind 0 as frame 0 sees it; 2 at (1.2, 0.02), in
  // the same place as 0; 3 at (1, 1), ahead of frame 1 only; 4 has no place.
  std::map<ObjectId, io::ObjectTruth> objects = {{ObjectId(0), at(1, 0)},
                                                 {ObjectId(1), at(1.5, 0)},
                                                 {ObjectId(2), at(1.2, 0.02)},
                                                 {ObjectId(3), at(1, 1)}};
  const std::vector<Frame> frames = {
      {FrameId(0), 0.0, Eigen::Isometry3d::Identity(), {}},
      {FrameId(1), 1.0, makeRigid(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 1, 0)), {}}};
  const Episode bare("e", camera(), frames, {});
  std::vector<Detection> dets;
  const auto add = [&](std::int64_t frame, std::int64_t object, Eigen::Vector3d centre) {
    Detection d;
    d.id = DetectionId(static_cast<std::int64_t>(dets.size()));
    d.frame_id = FrameId(frame);
    d.box_px = boxAround(bare, static_cast<std::size_t>(frame), centre);
    d.label = "toy";
    d.object_id = ObjectId(object);
    dets.push_back(d);
  };
  add(0, 0, objects[ObjectId(0)].center);    // 0
  add(1, 1, Eigen::Vector3d(1.5, 1, 0.1));   // 1: object 1, seen off to the side
  add(1, 2, Eigen::Vector3d(1.2, 1, 0.1));   // 2
  add(1, 3, objects[ObjectId(3)].center);    // 3
  add(1, -1, Eigen::Vector3d(1, 1.1, 0.1));  // 4: a false positive
  add(1, 4, Eigen::Vector3d(1, 0.9, 0.1));   // 5: object 4, no place
  add(1, 0, Eigen::Vector3d(1, 0, 0.1));     // 6: object 0 again (right pair)
  const std::vector<Episode> episodes = {Episode("e", camera(), frames, dets)};
  mining::PairSet pairs;
  pairs.method = "test";
  pairs.episodes = {"e"};
  for (const std::int64_t other : {1, 2, 3, 4, 5, 6}) {
    mining::Pair p;
    p.anchor = DetectionId(0);
    p.positive = DetectionId(other);
    p.anchor_frame = FrameId(0);
    p.positive_frame = FrameId(1);
    p.score = 1.0;
    pairs.pairs.push_back(p);
  }
  ExplainOptions options;
  options.max_depth_m = 2.0;
  const std::vector<std::map<ObjectId, io::ObjectTruth>> truth = {objects};
  const FalsePairBreakdown b = explainFalsePairs(episodes, pairs, truth, options);
  EXPECT_EQ(b.pairs, 6u);
  EXPECT_EQ(b.wrong_pairs, 5u);
  ASSERT_EQ(b.causes.size(), 5u);
  const std::vector<std::pair<std::string, std::size_t>> expected = {{"false_positive", 1},
                                                                     {"unlocated", 1},
                                                                     {"same_place", 1},
                                                                     {"depth_ambiguity", 1},
                                                                     {"other", 1}};
  for (std::size_t c = 0; c < expected.size(); ++c) {
    EXPECT_EQ(b.causes[c].cause, expected[c].first);
    EXPECT_EQ(b.causes[c].pairs, expected[c].second) << expected[c].first;
    EXPECT_DOUBLE_EQ(b.causes[c].share, 0.2);
  }
  // Within 1.2 m object 1 lies beyond frame 0's reach: no longer a depth ambiguity.
  options.max_depth_m = 1.2;
  const FalsePairBreakdown near = explainFalsePairs(episodes, pairs, truth, options);
  EXPECT_EQ(near.causes[3].pairs, 0u);
  EXPECT_EQ(near.causes[4].pairs, 2u);
  // Without objects.csv every located cause becomes unlocated.
  const std::vector<std::map<ObjectId, io::ObjectTruth>> none = {{}};
  const FalsePairBreakdown unlocated = explainFalsePairs(episodes, pairs, none, options);
  EXPECT_EQ(unlocated.causes[1].pairs, 4u);
  // Parts of a dataset add up: the two runs as if they were two episodes.
  const std::vector<FalsePairBreakdown> parts = {near, unlocated};
  const FalsePairBreakdown sum = combineBreakdowns(parts);
  EXPECT_EQ(sum.pairs, 12u);
  EXPECT_EQ(sum.wrong_pairs, 10u);
  EXPECT_EQ(sum.causes[1].pairs, 5u);  // 1 + 4
  EXPECT_DOUBLE_EQ(sum.causes[1].share, 0.5);
  EXPECT_EQ(combineBreakdowns({}).causes.size(), 5u);
  EXPECT_EQ(combineBreakdowns({}).causes[4].share, 0.0);
  FalsePairBreakdown broken = near;
  broken.causes.pop_back();
  EXPECT_THROW((void)combineBreakdowns(std::vector<FalsePairBreakdown>{broken}),
               std::invalid_argument);
}

TEST(ExplainOptions, ValidateNamesTheField) {
  ExplainOptions o;
  o.same_place_m = 0.0;
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.max_depth_m = std::nan("");
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace voxmatch::eval
