#include "voxmatch/sim/detector.hpp"

#include <cmath>

#include "test_util.hpp"
#include "voxmatch/core/transform.hpp"

namespace voxmatch::sim {
namespace {

// An ideal 640×480 camera, fx = fy = 320, 8 cm above the world origin, looking along +x.
Camera pinhole() { return test::pinholeCamera(320); }

Eigen::Isometry3d lookingAlongX(const Eigen::Vector3d& position) {
  // Camera z = world x, camera x = world −y, camera y = world −z.
  return makeRigid(Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5), position);
}

OrientedBox box(double cx, double cy, double length, double width, double z_min, double z_max,
                double yaw = 0.0) {
  OrientedBox b;
  b.center_xy = {cx, cy};
  b.yaw = yaw;
  b.half_extent = {length / 2, width / 2};
  b.z_min = z_min;
  b.z_max = z_max;
  return b;
}

Scene emptyRoom() {
  Scene s;
  s.bounds = Eigen::AlignedBox2d(Eigen::Vector2d(-1, -3), Eigen::Vector2d(5, 3));
  s.rooms.push_back({0, s.bounds});
  return s;
}

SceneObject object(int id, ObjectClass c, const OrientedBox& b) {
  SceneObject o;
  o.id = ObjectId(id);
  o.object_class = c;
  o.extent = b;
  o.parts = {b};
  return o;
}

const Eigen::Isometry3d kEye = lookingAlongX({0, 0, 0.08});

TEST(VisiblePart, BoxOfAFullyVisibleCubeIsItsProjectedFrontFace) {
  // A 20 cm cube whose front face is the plane x = 1: the camera (8 cm up) sees only that
  // face; its corners (1, ±0.1, 0 | 0.2) project to u = 320 ∓ 32, v = 240 + 320·(0.08 − z).
  const Scene scene = emptyRoom();
  const Occluders occluders(scene, kEye.translation(), 3.0);
  const auto v = visiblePart({box(1.1, 0, 0.2, 0.2, 0, 0.2)}, pinhole(), kEye, occluders, 5);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->box_px.x_min, 288.0, 1e-9);
  EXPECT_NEAR(v->box_px.x_max, 352.0, 1e-9);
  EXPECT_NEAR(v->box_px.y_min, 201.6, 1e-9);
  EXPECT_NEAR(v->box_px.y_max, 265.6, 1e-9);
  EXPECT_DOUBLE_EQ(v->visible_fraction, 1.0);
  EXPECT_FALSE(v->truncated);
  EXPECT_EQ(v->facing_samples, 25);  // one 5×5 face
}

TEST(VisiblePart, NothingBehindAWall) {
  Scene scene = emptyRoom();
  scene.walls.push_back({{0.5, -1.0}, {0.5, 1.0}, 0.1});
  const Occluders occluders(scene, kEye.translation(), 3.0);
  EXPECT_FALSE(visiblePart({box(1.1, 0, 0.2, 0.2, 0, 0.2)}, pinhole(), kEye, occluders, 5));
}

TEST(VisiblePart, AnOccluderHidesPartOfTheObject) {
  // A post at x = 0.6 covering world y ∈ [−0.01, 0.2] hides the cube's half with y ≥ 0
  // (the image's left half); the samples at y = −0.1 and −0.05 stay visible: u ∈ [336, 352].
  Scene scene = emptyRoom();
  Furniture post;
  post.extent = box(0.6, 0.095, 0.02, 0.21, 0, 1.0);
  post.parts = {post.extent};
  scene.furniture.push_back(post);
  const Occluders occluders(scene, kEye.translation(), 3.0);
  const auto v = visiblePart({box(1.1, 0, 0.2, 0.2, 0, 0.2)}, pinhole(), kEye, occluders, 5);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->box_px.x_min, 336.0, 1e-9);
  EXPECT_NEAR(v->box_px.x_max, 352.0, 1e-9);
  EXPECT_DOUBLE_EQ(v->visible_fraction, 10.0 / 25.0);
}

TEST(VisiblePart, TruncatedAtTheImageBorder) {
  const Scene scene = emptyRoom();
  const Occluders occluders(scene, kEye.translation(), 3.0);
  // World y ∈ [0.9, 1.1] at x ≥ 1 reaches beyond the left image border (u < 0).
  const auto v = visiblePart({box(1.1, 1.0, 0.2, 0.2, 0, 0.2)}, pinhole(), kEye, occluders, 5);
  ASSERT_TRUE(v);
  EXPECT_TRUE(v->truncated);
  EXPECT_DOUBLE_EQ(v->box_px.x_min, 0.0);
  EXPECT_GT(v->box_px.x_max, 0.0);
  EXPECT_LT(v->visible_fraction, 1.0);
}

TEST(VisiblePart, NothingBehindTheCamera) {
  const Scene scene = emptyRoom();
  const Occluders occluders(scene, kEye.translation(), 3.0);
  EXPECT_FALSE(visiblePart({box(-1.0, 0, 0.2, 0.2, 0, 0.2)}, pinhole(), kEye, occluders, 5));
}

DetectorOptions certain() {
  DetectorOptions o;
  o.max_probability = 1.0;
  o.box_jitter = 0.0;
  o.label_confusion = 0.0;
  o.random_false_positive_rate = 0.0;
  o.site_false_positive_rate = 1.0;
  return o;
}

TEST(DetectFrame, ANearVisibleObjectIsDetectedWithItsVisibleBox) {
  Scene scene = emptyRoom();
  scene.objects.push_back(object(0, ObjectClass::kShoe, box(0.6, 0, 0.2, 0.2, 0, 0.2)));
  Rng rng(1);
  const auto detections = detectFrame(scene, pinhole(), kEye, certain(), rng);
  ASSERT_EQ(detections.size(), 1u);
  const Occluders occluders(scene, kEye.translation(), 3.0);
  const auto v = visiblePart(scene.objects[0].parts, pinhole(), kEye, occluders, 5);
  EXPECT_EQ(detections[0].box_px, v->box_px);
  EXPECT_EQ(detections[0].label, ObjectClass::kShoe);
  EXPECT_EQ(detections[0].object_id, ObjectId(0));
  EXPECT_GE(detections[0].score, 0.05);
  EXPECT_LE(detections[0].score, 0.99);
}

TEST(DetectFrame, NothingBeyondTheRange) {
  Scene scene = emptyRoom();
  scene.objects.push_back(object(0, ObjectClass::kShoe, box(2.0, 0, 0.3, 0.3, 0, 0.3)));
  Rng rng(1);
  DetectorOptions o = certain();
  o.range_m = 1.5;
  EXPECT_TRUE(detectFrame(scene, pinhole(), kEye, o, rng).empty());
}

TEST(DetectFrame, FalsePositiveSitesFireAsObjectMinusOne) {
  Scene scene = emptyRoom();
  scene.false_positive_sites.push_back({0, ObjectClass::kTowel, box(0.6, 0, 0.4, 0.4, 0, 0.004)});
  Rng rng(2);
  const auto detections = detectFrame(scene, pinhole(), kEye, certain(), rng);
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_EQ(detections[0].object_id, kFalsePositiveObject);
  EXPECT_EQ(detections[0].label, ObjectClass::kTowel);
}

TEST(DetectFrame, RandomFalsePositivesLieInTheLowerImage) {
  const Scene scene = emptyRoom();
  DetectorOptions o = certain();
  o.random_false_positive_rate = 1.0;
  Rng rng(3);
  for (int i = 0; i < 50; ++i) {
    const auto detections = detectFrame(scene, pinhole(), kEye, o, rng);
    ASSERT_EQ(detections.size(), 1u);
    const Box& b = detections[0].box_px;
    EXPECT_EQ(detections[0].object_id, kFalsePositiveObject);
    EXPECT_GE(b.y_min, 0.4 * 480 - 1e-9);
    EXPECT_LE(b.x_max, 640.0);
    EXPECT_GT(b.width(), 2.0);
  }
}

TEST(DetectFrame, JitterIsProportionalToBoxSize) {
  Scene scene = emptyRoom();
  scene.objects.push_back(object(0, ObjectClass::kBag, box(0.7, 0, 0.3, 0.3, 0, 0.3)));
  DetectorOptions o = certain();
  o.box_jitter = 0.05;
  const Occluders occluders(scene, kEye.translation(), 3.0);
  const Box exact = visiblePart(scene.objects[0].parts, pinhole(), kEye, occluders, 5)->box_px;
  Rng rng(4);
  double sum_sq = 0.0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const auto d = detectFrame(scene, pinhole(), kEye, o, rng);
    ASSERT_EQ(d.size(), 1u);
    sum_sq += std::pow(d[0].box_px.x_min - exact.x_min, 2);
  }
  // σ of an edge is 5 % of the width.
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.05 * exact.width(), 0.01 * exact.width());
}

TEST(DetectFrame, ConfusionPicksALookAlike) {
  Scene scene = emptyRoom();
  scene.objects.push_back(object(0, ObjectClass::kShoe, box(0.6, 0, 0.25, 0.1, 0, 0.1)));
  DetectorOptions o = certain();
  o.label_confusion = 1.0;
  Rng rng(5);
  const auto d = detectFrame(scene, pinhole(), kEye, o, rng);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].label, ObjectClass::kSlipper);  // the shoe's only look-alike
}

TEST(DetectorOptions, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(DetectorOptions().validate());
  DetectorOptions o;
  o.max_probability = 1.5;
  EXPECT_THROW(o.validate(), OptionError);
  o = DetectorOptions();
  o.range_m = 0;
  EXPECT_THROW(o.validate(), OptionError);
  o = DetectorOptions();
  o.max_samples_per_edge = 1;
  EXPECT_THROW(o.validate(), OptionError);
  o = DetectorOptions();
  o.box_jitter = std::nan("");
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace voxmatch::sim
