#include "voxmatch/io/kitti.hpp"

#include <map>
#include <random>

#include "test_util.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/io/objects_csv.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::io {
namespace {

using test::kittiExample;
using test::TempDir;

KittiImportOptions example(KittiPoseSource source = KittiPoseSource::kOxts) {
  KittiImportOptions o;
  o.labels = kittiExample() / "label_02" / "0000.txt";
  o.poses =
      kittiExample() / (source == KittiPoseSource::kOxts ? "oxts_tum" : "orbslam3") / "0000.txt";
  o.calibration = kittiExample() / "calib" / "2011_09_26.txt";
  o.pose_source = source;
  return o;
}

TEST(KittiCalibration, CameraReproducesP2OnRectifiedPoints) {
  const KittiCalibration calib = readKittiCalibration(example().calibration);
  const Camera camera = calib.camera(1242, 375);
  const Eigen::Isometry3d camera_from_rect0 =
      camera.body_from_camera.inverse() * calib.rect0FromImu().inverse();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> xy(-10, 10);
  std::uniform_real_distribution<double> z(2, 60);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d p_in_rect0(xy(rng), xy(rng), z(rng));
    const Eigen::Vector3d h = calib.P2 * p_in_rect0.homogeneous();
    const Eigen::Vector2d expected = h.head<2>() / h.z();
    const auto pixel = camera.project(camera_from_rect0 * p_in_rect0);
    ASSERT_TRUE(pixel);
    EXPECT_LT((*pixel - expected).norm(), 1e-9);
  }
}

TEST(KittiCalibration, BodyFrameIsForwardLeftUp) {
  const Camera camera = readKittiCalibration(example().calibration).camera(1242, 375);
  const Eigen::Matrix3d r = camera.body_from_camera.rotation();
  // The optical axis points forward (body x), image x right (body −y), image y down (−z).
  EXPECT_GT((r * Eigen::Vector3d::UnitZ()).x(), 0.99);
  EXPECT_GT((r * Eigen::Vector3d::UnitX()).y(), -1.01);
  EXPECT_LT((r * Eigen::Vector3d::UnitX()).y(), -0.99);
  EXPECT_LT((r * Eigen::Vector3d::UnitY()).z(), -0.99);
  // The camera sits above and in front of the IMU.
  EXPECT_GT(camera.body_from_camera.translation().x(), 0.5);
  EXPECT_GT(camera.body_from_camera.translation().z(), 0.5);
}

TEST(KittiCalibration, ShippedRigEqualsTheImportedCamera) {
  const Camera imported = readKittiCalibration(example().calibration).camera(1242, 375);
  const Camera shipped = readCamera(std::filesystem::path(VOXMATCH_SOURCE_DIR) / "calib" /
                                    "kitti_2011_09_26_image02.yaml");
  EXPECT_EQ(shipped.width_px, imported.width_px);
  EXPECT_EQ(shipped.height_px, imported.height_px);
  EXPECT_EQ(shipped.K, imported.K);
  EXPECT_EQ(shipped.distortion_model, DistortionModel::kNone);
  EXPECT_TRUE(shipped.body_from_camera.isApprox(imported.body_from_camera, 1e-12));
}

TEST(KittiCalibration, RejectsBadFiles) {
  TempDir dir;
  test::writeText(dir / "c.txt", "P2: 1 2 3\n");
  EXPECT_DATA_ERROR((void)readKittiCalibration(dir / "c.txt"), "c.txt:1",
                    "P2: expected 12 numbers");
  test::writeText(dir / "c.txt", "P2: 1 0 0 0 0 1 0 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 x\n");
  EXPECT_DATA_ERROR((void)readKittiCalibration(dir / "c.txt"), "c.txt:2", "malformed number (x)");
  test::writeText(dir / "c.txt", "P2: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_DATA_ERROR((void)readKittiCalibration(dir / "c.txt"), "c.txt",
                    "missing calibration entry (R0_rect)");
  test::writeText(dir / "c.txt", "P2: 1 0 0 0 0 1 0 0 0 0 1 0\nP2: 2 0 0 0 0 2 0 0 0 0 1 0\n");
  EXPECT_DATA_ERROR((void)readKittiCalibration(dir / "c.txt"), "c.txt:2",
                    "key given twice (first on line 1) (P2)");
}

TEST(KittiLabels, RejectsBadLines) {
  TempDir dir;
  test::writeText(dir / "l.txt", "0 1 Car 0 0 0 10 10 5 20 1 1 1 0 0 5 0\n");
  EXPECT_DATA_ERROR((void)readKittiLabels(dir / "l.txt"), "l.txt:1", "box has x2 <= x1");
  test::writeText(dir / "l.txt", "0 1 Car 0 0 0 10 10 50 20 1 1 1 0 0 5\n");
  EXPECT_DATA_ERROR((void)readKittiLabels(dir / "l.txt"), "l.txt:1", "expected 17 fields");
  test::writeText(dir / "l.txt", "-3 1 Car 0 0 0 10 10 50 20 1 1 1 0 0 5 0\n");
  EXPECT_DATA_ERROR((void)readKittiLabels(dir / "l.txt"), "l.txt:1", "negative frame (-3)");
  test::writeText(dir / "l.txt", "0 1 Car 0 4294967297 0 10 10 50 20 1 1 1 0 0 5 0\n");
  EXPECT_DATA_ERROR((void)readKittiLabels(dir / "l.txt"), "l.txt:1",
                    "occluded: must be -1, 0, 1, 2 or 3 (4294967297)");
}

TEST(KittiImport, Sequence0000HasTheKnownCounts) {
  const KittiSequence s = importKittiSequence(example(), "kitti_0000");
  EXPECT_EQ(s.episode.frames().size(), 154u);
  EXPECT_EQ(s.episode.detections().size(), 711u);
  EXPECT_EQ(s.trajectory.size(), 154u);
  EXPECT_TRUE(s.episode.hasGroundTruth());
  EXPECT_DOUBLE_EQ(s.episode.frames().back().timestamp_s, 15.3);
  for (const Detection& d : s.episode.detections()) {
    EXPECT_NE(d.label, "DontCare");
    EXPECT_GE(d.object_id->value(), 0);
  }
  // Frame 0 carries a Van (track 0), a Cyclist (1) and a Pedestrian (2) first.
  EXPECT_EQ(s.episode.detections()[0].label, "Van");
  EXPECT_EQ(s.episode.detections()[1].object_id, ObjectId(1));
  EXPECT_EQ(s.episode.detections()[0].box_px,
            (Box{296.744956, 161.752147, 455.226042, 292.372804}));
}

TEST(KittiImport, TimestampsAreExactTenthsOfASecond) {
  const KittiSequence s = importKittiSequence(example(), "k");
  EXPECT_EQ(s.episode.frames()[3].timestamp_s, 0.3);
  EXPECT_EQ(s.episode.frames()[7].timestamp_s, 0.7);
}

TEST(KittiImport, ImageSizeMustFitTheCalibrationAndTheBoxes) {
  KittiImportOptions o = example();
  o.image_width_px = 100;
  o.image_height_px = 100;
  EXPECT_DATA_ERROR((void)importKittiSequence(o, "k"), "2011_09_26.txt",
                    "invalid camera for image size 100x100");
  o = example();
  o.image_width_px = 640;  // the principal point fits, but boxes reach x = 1241
  EXPECT_DATA_ERROR((void)importKittiSequence(o, "k"), "0000.txt:", "box far outside the 640x375");
  o = example();
  o.frame_period_s = 0;
  EXPECT_THROW((void)importKittiSequence(o, "k"), OptionError);
}

TEST(KittiImport, EverySharedSequenceHasItsDocumentedCounts) {
  const auto root = test::sharedKitti();
  if (root.empty()) GTEST_SKIP() << "shared KITTI data not present";
  const std::map<std::string, std::pair<std::size_t, std::size_t>> expected = {
      {"0000", {154, 711}}, {"0001", {447, 3030}}, {"0002", {233, 1497}},
      {"0003", {144, 388}}, {"0004", {314, 1113}}, {"0005", {297, 1476}}};
  for (const auto& [sequence, counts] : expected) {
    for (const auto source : {KittiPoseSource::kOxts, KittiPoseSource::kOrbSlam3}) {
      KittiImportOptions o;
      o.labels = root / "label_02" / (sequence + ".txt");
      o.poses =
          root / (source == KittiPoseSource::kOxts ? "oxts_tum" : "orbslam3") / (sequence + ".txt");
      o.calibration = root / "calib" / "2011_09_26.txt";
      o.pose_source = source;
      const KittiSequence s = importKittiSequence(o, sequence);
      EXPECT_EQ(s.episode.frames().size(), counts.first) << sequence;
      EXPECT_EQ(s.episode.detections().size(), counts.second) << sequence;
    }
  }
}

TEST(KittiImport, OrbSlamPosesAgreeWithOxtsToAFewPercent) {
  const KittiSequence oxts = importKittiSequence(example(KittiPoseSource::kOxts), "a");
  const KittiSequence orb = importKittiSequence(example(KittiPoseSource::kOrbSlam3), "b");
  ASSERT_EQ(oxts.trajectory.size(), orb.trajectory.size());
  // Both start at the body frame of frame 0.
  EXPECT_LT(orb.trajectory.poses().front().translation().norm(), 1e-9);
  const double length_m = oxts.trajectory.pathLength();
  EXPECT_GT(length_m, 50.0);
  double worst_m = 0.0;
  for (std::size_t i = 0; i < oxts.trajectory.size(); ++i) {
    worst_m = std::max(worst_m, (oxts.trajectory.poses()[i].translation() -
                                 orb.trajectory.poses()[i].translation())
                                    .norm());
  }
  // ORB-SLAM3's stereo scale runs ~6 % long on this sequence (74 m against 69 m).
  EXPECT_LT(worst_m / length_m, 0.10);
}

// A parked car seen over many frames: its labelled position, taken into the world through the
// poses and the extrinsic, must stay put, and the world point must reproject onto its boxes.
// Track 14 of sequence 0000 is a car parked on the right, seen from 27 m down to 20 m over 28
// frames while the vehicle drives past.
TEST(KittiImport, ParkedCarStaysPutAndReprojectsOntoItsBoxes) {
  const KittiSequence s = importKittiSequence(example(), "kitti_0000");
  const Episode& e = s.episode;
  const Eigen::Isometry3d imu_from_rect0 =
      readKittiCalibration(example().calibration).rect0FromImu().inverse();
  std::vector<KittiLabel> car;
  std::vector<Eigen::Vector3d> center_in_world;
  for (const KittiLabel& label : readKittiLabels(example().labels)) {
    if (label.track_id != 14) continue;
    car.push_back(label);
    // KITTI gives the bottom centre; the box centre is half a height up (−y in rect0).
    const Eigen::Vector3d center_in_rect0 =
        label.bottom_center_in_rect0 - Eigen::Vector3d(0, label.size_hwl_m.x() / 2, 0);
    center_in_world.push_back(e.frame(FrameId(label.frame)).world_from_body * imu_from_rect0 *
                              center_in_rect0);
  }
  ASSERT_EQ(car.size(), 28u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : center_in_world) mean += p;
  mean /= static_cast<double>(center_in_world.size());
  double radius_m = 0.0;
  double worst_px = 0.0;
  for (std::size_t i = 0; i < car.size(); ++i) {
    radius_m = std::max(radius_m, (center_in_world[i] - mean).norm());
    const Frame& frame = e.frame(FrameId(car[i].frame));
    const auto pixel = e.camera().project(e.worldFromCamera(frame).inverse() * mean);
    ASSERT_TRUE(pixel);
    worst_px = std::max(worst_px, (*pixel - car[i].box_px.center()).norm());
  }
  EXPECT_LT(radius_m, 0.5);
  EXPECT_LT(worst_px, 8.0);
}

TEST(KittiImport, StaticOnlyKeepsTheParkedCarAndDropsMovingTracks) {
  const KittiSequence all = importKittiSequence(example(), "kitti_0000");
  KittiImportOptions o = example();
  o.static_only = true;
  const KittiSequence parked = importKittiSequence(o, "kitti_0000");
  // Without static_only every track is reported, each flagged by its spread.
  std::map<std::int64_t, KittiTrack> by_id;
  for (const KittiTrack& t : all.tracks) by_id[t.track_id] = t;
  ASSERT_TRUE(by_id.count(14));
  EXPECT_TRUE(by_id[14].is_static);  // the parked car of the test above
  EXPECT_LT(by_id[14].spread_m, 0.5);
  EXPECT_EQ(by_id[14].labels, 28u);
  // Track 0 is the van driving ahead of the car through the whole sequence.
  ASSERT_TRUE(by_id.count(0));
  EXPECT_FALSE(by_id[0].is_static);
  EXPECT_GT(by_id[0].spread_m, 5.0);
  std::size_t kept_labels = 0;
  for (const KittiTrack& t : parked.tracks) {
    EXPECT_TRUE(t.is_static) << t.track_id;
    EXPECT_LE(t.spread_m, o.static_radius_m);
    kept_labels += t.labels;
  }
  EXPECT_EQ(parked.episode.detections().size(), kept_labels);
  EXPECT_LT(parked.tracks.size(), all.tracks.size());
  for (const Detection& d : parked.episode.detections()) {
    EXPECT_TRUE(by_id.at(d.object_id->value()).is_static);
  }
  // A tighter radius keeps fewer tracks.
  o.static_radius_m = 0.25;
  EXPECT_LT(importKittiSequence(o, "k").tracks.size(), parked.tracks.size());
}

TEST(KittiImport, StaticOnlyWithOrbSlamPosesDecidesWithTheOxtsReference) {
  KittiImportOptions o = example(KittiPoseSource::kOrbSlam3);
  o.static_only = true;
  EXPECT_THROW((void)importKittiSequence(o, "k"), OptionError);  // no reference given
  o.reference_poses = example().poses;
  const KittiSequence orb = importKittiSequence(o, "k");
  KittiImportOptions oxts = example();
  oxts.static_only = true;
  const KittiSequence reference = importKittiSequence(oxts, "k");
  ASSERT_EQ(orb.tracks.size(), reference.tracks.size());
  for (std::size_t i = 0; i < orb.tracks.size(); ++i) {
    EXPECT_EQ(orb.tracks[i].track_id, reference.tracks[i].track_id);
    EXPECT_DOUBLE_EQ(orb.tracks[i].spread_m, reference.tracks[i].spread_m);
  }
  o.static_radius_m = 0.0;
  EXPECT_THROW((void)importKittiSequence(o, "k"), OptionError);
}

TEST(KittiImport, ObjectsCsvReadsBackAsTheTrackCentres) {
  KittiImportOptions o = example();
  o.static_only = true;
  const KittiSequence s = importKittiSequence(o, "k");
  TempDir dir;
  test::writeText(dir / "objects.csv", kittiObjectsCsv(s.tracks));
  const auto objects = readObjectsCsv(dir / "objects.csv");
  ASSERT_EQ(objects.size(), s.tracks.size());
  for (const KittiTrack& t : s.tracks) {
    const ObjectTruth& truth = objects.at(ObjectId(t.track_id));
    EXPECT_EQ(truth.label, t.type);
    EXPECT_NEAR((truth.center - t.center_in_world).norm(), 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace voxmatch::io
