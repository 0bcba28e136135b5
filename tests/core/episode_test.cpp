#include "voxmatch/core/episode.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace voxmatch {
namespace {

Camera camera() {
  Camera c = test::pinholeCamera(400);
  c.body_from_camera.translation() = Eigen::Vector3d(0.1, 0, 0.05);
  return c;
}

std::vector<Frame> frames() {
  std::vector<Frame> f(3);
  for (int i = 0; i < 3; ++i) {
    f[static_cast<std::size_t>(i)].id = FrameId(10 + i);
    f[static_cast<std::size_t>(i)].timestamp_s = 0.1 * i;
    f[static_cast<std::size_t>(i)].world_from_body.translation() = Eigen::Vector3d(i, 0, 0);
  }
  return f;
}

Detection detection(std::int64_t id, std::int64_t frame, std::optional<std::int64_t> object = {}) {
  Detection d;
  d.id = DetectionId(id);
  d.frame_id = FrameId(frame);
  d.box_px = {10, 20, 30, 60};
  d.label = "sock";
  if (object) d.object_id = ObjectId(*object);
  return d;
}

TEST(Box, Geometry) {
  const Box b{10, 20, 30, 60};
  EXPECT_DOUBLE_EQ(b.width(), 20);
  EXPECT_DOUBLE_EQ(b.height(), 40);
  EXPECT_DOUBLE_EQ(b.area(), 800);
  EXPECT_EQ(b.center(), Eigen::Vector2d(20, 40));
}

TEST(Episode, LooksUpFramesById) {
  const Episode e("ep", camera(), frames(), {detection(0, 11)});
  ASSERT_TRUE(e.frameIndex(FrameId(12)));
  EXPECT_EQ(*e.frameIndex(FrameId(12)), 2u);
  EXPECT_FALSE(e.frameIndex(FrameId(3)));
  EXPECT_EQ(e.frame(FrameId(11)).timestamp_s, 0.1);
  EXPECT_THROW((void)e.frame(FrameId(99)), std::out_of_range);
}

TEST(Episode, WorldFromCameraComposesBodyAndExtrinsic) {
  const Episode e("ep", camera(), frames(), {});
  const Eigen::Isometry3d world_from_camera = e.worldFromCamera(e.frames()[2]);
  EXPECT_TRUE(world_from_camera.translation().isApprox(Eigen::Vector3d(2.1, 0, 0.05)));
}

TEST(Episode, GroundTruthOnlyWhenEveryDetectionHasIt) {
  EXPECT_FALSE(Episode("a", camera(), frames(), {detection(0, 10)}).hasGroundTruth());
  EXPECT_TRUE(Episode("b", camera(), frames(), {detection(0, 10, 1), detection(1, 11, -1)})
                  .hasGroundTruth());
  EXPECT_THROW(Episode("c", camera(), frames(), {detection(0, 10, 1), detection(1, 11)}),
               std::invalid_argument);
}

TEST(Episode, RejectsBrokenInvariants) {
  auto f = frames();
  f[1].id = f[0].id;
  EXPECT_THROW(Episode("a", camera(), f, {}), std::invalid_argument);
  f = frames();
  f[2].timestamp_s = f[1].timestamp_s;
  EXPECT_THROW(Episode("a", camera(), f, {}), std::invalid_argument);
  EXPECT_THROW(Episode("a", camera(), frames(), {detection(0, 10), detection(0, 11)}),
               std::invalid_argument);
  EXPECT_THROW(Episode("a", camera(), frames(), {detection(0, 42)}), std::invalid_argument);
  Camera bad = camera();
  bad.K(0, 0) = 0;
  EXPECT_THROW(Episode("a", bad, frames(), {}), std::invalid_argument);
}

TEST(StrongId, ComparesAndHashesByValue) {
  EXPECT_LT(FrameId(1), FrameId(2));
  EXPECT_EQ(DetectionId(5), DetectionId(5));
  EXPECT_EQ(std::hash<ObjectId>{}(ObjectId(9)), std::hash<ObjectId>{}(ObjectId(9)));
  EXPECT_EQ(kFalsePositiveObject.value(), -1);
}

}  // namespace
}  // namespace voxmatch
