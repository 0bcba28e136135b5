#include "voxmatch/sim/simulator.hpp"

#include <cmath>
#include <map>
#include <set>

#include "test_util.hpp"
#include "voxmatch/core/summary.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/io/csv.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/trajectory_io.hpp"

namespace voxmatch::sim {
namespace {

using test::TempDir;

SimulatorOptions twoRooms() {
  SimulatorOptions o = SimulatorOptions::preset(Preset::kTiny);
  o.home.min_rooms = o.home.max_rooms = 2;
  o.home.room_area_min_m2 = 9.0;
  o.home.room_area_max_m2 = 10.0;
  o.home.clutter = ClutterLevel::kCluttered;
  return o;
}

std::map<std::string, std::string> filesUnder(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) {
      files[std::filesystem::relative(entry.path(), root).string()] = test::readText(entry.path());
    }
  }
  return files;
}

TEST(Simulator, SameSeedSameBytesWhateverTheThreadCount) {
  TempDir dir;
  SimulatorOptions o = SimulatorOptions::preset(Preset::kTiny);
  o.homes = 3;
  simulateDataset(o, dir / "one", false, true, 1);
  simulateDataset(o, dir / "two", false, true, 2);
  const auto one = filesUnder(dir / "one");
  const auto two = filesUnder(dir / "two");
  EXPECT_EQ(one.size(), 3u * 9u);  // nine files per home
  EXPECT_TRUE(one == two);
  o.seed = 2;
  simulateDataset(o, dir / "other", false, false, 2);
  EXPECT_NE(filesUnder(dir / "other").at("home_0001/detections.csv"),
            one.at("home_0001/detections.csv"));
}

TEST(Simulator, WritesAValidSessionWithGroundTruth) {
  TempDir dir;
  SimulatorOptions o = twoRooms();
  const DatasetSummary summary = simulateDataset(o, dir / "data", false, true, 0);
  const auto folder = dir / "data" / "home_0001";
  for (const char* name :
       {"camera.yaml", "camera_true.yaml", "trajectory.txt", "trajectory_true.txt", "frames.csv",
        "detections.csv", "objects.csv", "scene.json", "home.png"}) {
    EXPECT_TRUE(std::filesystem::exists(folder / name)) << name;
  }
  const Episode e = io::readSession(folder);
  EXPECT_EQ(e.id(), "home_0001");
  EXPECT_TRUE(e.hasGroundTruth());
  EXPECT_EQ(e.frames().size(), summary.frames);
  EXPECT_EQ(e.detections().size(), summary.detections);
  EXPECT_GT(summary.detections, 0u);
  // The logged trajectory is not the true one, but stays close.
  const Trajectory logged = io::readTumTrajectory(folder / "trajectory.txt");
  const Trajectory truth = io::readTumTrajectory(folder / "trajectory_true.txt");
  ASSERT_EQ(logged.size(), truth.size());
  const double error =
      (logged.poses().back().translation() - truth.poses().back().translation()).norm();
  EXPECT_GT(error, 0.0);
  EXPECT_LT(error, 0.1 * truth.pathLength());
  EXPECT_DATA_ERROR(simulateDataset(o, dir / "data", false, false, 1), "data", "already exists");
}

TEST(Simulator, TrueDetectionsShowTheVisiblePartOfTheirObjectNeverThroughWalls) {
  for (const std::uint64_t seed : {1, 2, 3}) {
    SimulatorOptions o = twoRooms();
    o.seed = seed;
    const SimulatedHome home = simulateHome(o, 0);
    ASSERT_FALSE(home.scene.walls.empty());
    Scene walls_only;
    walls_only.walls = home.scene.walls;
    std::size_t true_detections = 0;
    for (const Detection& d : home.episode.detections()) {
      if (*d.object_id == kFalsePositiveObject) continue;
      ++true_detections;
      const auto& object = home.scene.objects.at(static_cast<std::size_t>(d.object_id->value()));
      const std::size_t frame = *home.episode.frameIndex(d.frame_id);
      const Eigen::Isometry3d world_from_camera =
          home.truth.poses()[frame] * home.true_camera.body_from_camera;
      const Eigen::Vector3d eye = world_from_camera.translation();
      // Some of the object is in sight when walls alone are considered …
      EXPECT_TRUE(visiblePart(object.parts, home.true_camera, world_from_camera,
                              Occluders(walls_only, eye, 5.0), 5))
          << "detection " << d.id << " sees through a wall";
      // … and the box overlaps the visible part's projection.
      const auto v = visiblePart(object.parts, home.true_camera, world_from_camera,
                                 Occluders(home.scene, eye, 5.0), o.detector.max_samples_per_edge);
      ASSERT_TRUE(v) << "detection " << d.id;
      const double ix =
          std::min(d.box_px.x_max, v->box_px.x_max) - std::max(d.box_px.x_min, v->box_px.x_min);
      const double iy =
          std::min(d.box_px.y_max, v->box_px.y_max) - std::max(d.box_px.y_min, v->box_px.y_min);
      EXPECT_GT(ix, 0.0) << "detection " << d.id;
      EXPECT_GT(iy, 0.0) << "detection " << d.id;
      // The label is the object's class or one of its look-alikes.
      const auto label = parseObjectClass(d.label);
      ASSERT_TRUE(label);
      const auto& confused = classSpec(object.object_class).confused_with;
      EXPECT_TRUE(*label == object.object_class ||
                  std::find(confused.begin(), confused.end(), *label) != confused.end());
    }
    EXPECT_GT(true_detections, 20u) << "seed " << seed;
  }
}

TEST(Simulator, FalsePositivesCarryObjectMinusOne) {
  SimulatorOptions o = twoRooms();
  o.detector.random_false_positive_rate = 0.05;
  const SimulatedHome home = simulateHome(o, 0);
  std::size_t false_positives = 0;
  for (std::size_t i = 0; i < home.episode.detections().size(); ++i) {
    const Detection& d = home.episode.detections()[i];
    if (*d.object_id == kFalsePositiveObject) {
      ++false_positives;
      EXPECT_EQ(home.true_class[i], -1);
    } else {
      EXPECT_GE(home.true_class[i], 0);
      EXPECT_LT(d.object_id->value(), static_cast<std::int64_t>(home.scene.objects.size()));
    }
  }
  EXPECT_GT(false_positives, home.episode.frames().size() / 40);
}

TEST(Simulator, ThePathNeverEntersFurnitureOrObjects) {
  const SimulatedHome home = simulateHome(SimulatorOptions::preset(Preset::kDemo), 0);
  const double radius = CoverageOptions().robot_radius_m;
  for (const Eigen::Isometry3d& pose : home.truth.poses()) {
    const Eigen::Vector2d p = pose.translation().head<2>();
    for (const Furniture& f : home.scene.furniture) {
      if (!f.onLegs()) {
        ASSERT_GE(f.extent.distanceXY(p), radius) << toString(f.type);
        continue;
      }
      for (const OrientedBox& part : f.parts) {
        if (part.z_min == 0.0) {
          ASSERT_GE(part.distanceXY(p), radius) << "leg of " << toString(f.type);
        }
      }
    }
    for (const SceneObject& o : home.scene.objects) {
      for (const OrientedBox& part : o.parts)
        ASSERT_GE(part.distanceXY(p), radius) << "object " << o.id;
    }
    for (const Wall& w : home.scene.walls) ASSERT_GE(w.box(2.5).distanceXY(p), radius);
  }
}

// The documented ranges (docs/simulator.md) of the default preset.
TEST(Simulator, DemoPresetViewsPerObjectAndBoxesPerFrameInTheirRanges) {
  std::size_t detections = 0;
  std::vector<Episode> episodes;
  for (int seed = 1; seed <= 3; ++seed) {
    SimulatorOptions o = SimulatorOptions::preset(Preset::kDemo);
    o.seed = static_cast<std::uint64_t>(seed);
    SimulatedHome home = simulateHome(o, 0);
    detections += home.episode.detections().size();
    const EpisodeSummary s = summarize(home.episode);
    EXPECT_GT(s.boxes_per_frame_mean, 0.05);
    EXPECT_LT(s.boxes_per_frame_mean, 0.4);
    EXPECT_LE(s.boxes_per_frame_max, 8u);
    episodes.push_back(std::move(home.episode));
  }
  const EpisodeSummary total = summarizeTotal(episodes);
  ASSERT_TRUE(total.ground_truth);
  EXPECT_GE(total.ground_truth->detections_per_object_median, 3.0);
  EXPECT_LE(total.ground_truth->detections_per_object_median, 20.0);
  EXPECT_GT(detections / 3, 500u);
  EXPECT_LT(detections / 3, 1500u);
}

// A 2° pitch, 1.5° yaw and 3 cm forward error move a box by hand-computable amounts: an
// object on the optical axis at distance d moves up by fy·tan(2°) (pitch down: nose-down
// is positive about the body's left-pointing y axis), right by fx·tan(1.5°), and grows by
// d / (d − 0.03).
TEST(Simulator, ExtrinsicPerturbationMovesBoxesByTheExpectedAmount) {
  Camera camera = vacuumCamera();
  camera.distortion_model = DistortionModel::kNone;
  camera.distortion = {};
  Scene scene;
  scene.bounds = Eigen::AlignedBox2d(Eigen::Vector2d(-1, -2), Eigen::Vector2d(4, 2));
  scene.rooms.push_back({0, scene.bounds});
  // A 2 cm cube centred on the nominal optical axis, 1 m ahead of the camera.
  const double d = 1.0;
  const Eigen::Vector3d axis_point = camera.body_from_camera * Eigen::Vector3d(0, 0, d);
  OrientedBox cube;
  cube.center_xy = axis_point.head<2>() + Eigen::Vector2d(0.01, 0);  // front face at distance d
  cube.half_extent = {0.01, 0.01};
  cube.z_min = axis_point.z() - 0.01;
  cube.z_max = axis_point.z() + 0.01;
  const auto boxFor = [&](const ExtrinsicPerturbation& p) {
    Camera c = camera;
    c.body_from_camera = p.apply(camera.body_from_camera);
    const Eigen::Isometry3d world_from_camera = c.body_from_camera;  // body at the origin
    return visiblePart({cube}, c, world_from_camera,
                       Occluders(scene, world_from_camera.translation(), 3), 5)
        ->box_px;
  };
  const Box nominal = boxFor({});
  EXPECT_NEAR(nominal.center().x(), 320.0, 1e-6);
  EXPECT_NEAR(nominal.center().y(), 240.0, 1e-6);

  ExtrinsicPerturbation pitch;
  pitch.rotation_deg = {0, 2, 0};
  EXPECT_NEAR(boxFor(pitch).center().y() - 240.0, -320.0 * std::tan(2.0 * M_PI / 180), 0.05);
  EXPECT_NEAR(boxFor(pitch).center().x(), 320.0, 0.05);

  ExtrinsicPerturbation yaw;
  yaw.rotation_deg = {0, 0, 1.5};
  EXPECT_NEAR(boxFor(yaw).center().x() - 320.0, 320.0 * std::tan(1.5 * M_PI / 180), 0.05);

  ExtrinsicPerturbation forward;
  forward.translation_m = {0.03, 0, 0};
  EXPECT_NEAR(boxFor(forward).width() / nominal.width(), d / (d - 0.03), 1e-6);

  ExtrinsicPerturbation roll;
  roll.rotation_deg = {1, 0, 0};
  EXPECT_TRUE(roll.apply(camera.body_from_camera)
                  .translation()
                  .isApprox(camera.body_from_camera.translation()));
  EXPECT_NEAR(rotationAngleBetween(roll.apply(camera.body_from_camera), camera.body_from_camera),
              M_PI / 180, 1e-12);
}

TEST(Simulator, PerturbedCameraIsLoggedNominalAndWrittenTrue) {
  SimulatorOptions o = SimulatorOptions::preset(Preset::kTiny);
  o.perturbation.rotation_deg = {1, 2, 1.5};
  o.perturbation.translation_m = {0.03, 0, 0};
  const SimulatedHome home = simulateHome(o, 0);
  EXPECT_TRUE(home.episode.camera().body_from_camera.isApprox(vacuumCamera().body_from_camera));
  EXPECT_FALSE(home.true_camera.body_from_camera.isApprox(vacuumCamera().body_from_camera, 1e-3));
  // The same home and path; only the boxes move.
  const SimulatedHome nominal = simulateHome(SimulatorOptions::preset(Preset::kTiny), 0);
  EXPECT_EQ(home.truth.size(), nominal.truth.size());
  EXPECT_EQ(home.scene.objects.size(), nominal.scene.objects.size());
}

TEST(Simulator, ShippedVacuumRigIsTheDefaultCamera) {
  const Camera shipped =
      io::readCamera(std::filesystem::path(VOXMATCH_SOURCE_DIR) / "calib" / "vacuum_640x480.yaml");
  const Camera c = vacuumCamera();
  EXPECT_EQ(shipped.K, c.K);
  EXPECT_EQ(shipped.distortion, c.distortion);
  EXPECT_EQ(shipped.width_px, 640);
  EXPECT_TRUE(shipped.body_from_camera.isApprox(c.body_from_camera, 1e-12));
  // About 90° horizontal field of view, 8 cm above the floor, looking along body x.
  EXPECT_NEAR(2 * std::atan(320.0 / c.K(0, 0)) * 180 / M_PI, 90.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.body_from_camera.translation().z(), 0.08);
  EXPECT_NEAR(
      (c.body_from_camera.rotation() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(),
      0.0, 1e-12);
}

SimulatorOptions withAppearance(const std::filesystem::path& root) {
  SimulatorOptions o = SimulatorOptions::preset(Preset::kTiny);
  o.homes = 2;
  o.home.clutter = ClutterLevel::kCluttered;
  o.appearance.root = root;
  o.appearance.crop = {24, 0.1};
  return o;
}

TEST(Simulator, AppearanceGivesEveryDetectionACropAndCategoryLabels) {
  TempDir dir;
  test::writeAppearanceFixture(dir / "eth", 3);
  SimulatorOptions o = withAppearance(dir / "eth");
  o.appearance.split = {2, 1};
  (void)simulateDataset(o, dir / "a", false, false, 1);
  (void)simulateDataset(o, dir / "b", false, false, 2);
  EXPECT_EQ(filesUnder(dir / "a"), filesUnder(dir / "b"));  // any thread count, same bytes
  const AppearanceLibrary library = AppearanceLibrary::load(dir / "eth");
  for (int home = 0; home < 2; ++home) {
    const auto folder = dir / "a" / homeName(home);
    const Episode episode = io::readSession(folder);
    ASSERT_FALSE(episode.detections().empty());
    for (const Detection& d : episode.detections()) {
      EXPECT_TRUE(appearanceCategoryIndex(d.label).has_value()) << d.label;
      const Image crop =
          io::readImage(folder / "crops" / (std::to_string(d.id.value()) + ".png"), 3);
      EXPECT_EQ(crop.width, 24);
      EXPECT_EQ(crop.height, 24);
    }
    // objects.csv: the category as label, and the instance, on the right side of the split.
    const io::CsvTable objects = io::CsvTable::read(folder / "objects.csv");
    const std::size_t c_label = objects.column("label"), c_instance = objects.column("instance");
    for (const auto& row : objects.rows()) {
      const AppearanceInstance* instance = library.find(row.fields[c_instance]);
      ASSERT_NE(instance, nullptr) << row.fields[c_instance];
      EXPECT_EQ(kAppearanceCategories[instance->category], row.fields[c_label]);
      EXPECT_EQ(instance->number <= 2, home == 0);
    }
    // No frames unless asked.
    EXPECT_FALSE(std::filesystem::exists(folder / "images"));
  }
}

TEST(Simulator, FramesAreRenderedForFramesWithDetections) {
  TempDir dir;
  test::writeAppearanceFixture(dir / "eth", 2);
  SimulatorOptions o = withAppearance(dir / "eth");
  o.homes = 1;
  o.camera.width_px = 160;
  o.camera.height_px = 120;
  o.camera.K << 80, 0, 80, 0, 80, 60, 0, 0, 1;
  o.detector.min_box_px = 3.0;
  o.appearance.frames = true;
  const AppearanceLibrary library = AppearanceLibrary::load(dir / "eth");
  const SimulatedHome home = simulateHome(o, 0, &library);
  std::set<FrameId> with_detection;
  for (const Detection& d : home.episode.detections()) with_detection.insert(d.frame_id);
  ASSERT_FALSE(with_detection.empty());
  for (const Frame& f : home.episode.frames()) {
    EXPECT_EQ(f.image.has_value(), with_detection.count(f.id) == 1);
  }
  std::filesystem::create_directories(dir / "h");
  writeHome(dir / "h", home, false);
  renderHomeImages(dir / "h", home, library, o, 0);
  const Episode read = io::readSession(dir / "h");
  for (const Frame& f : read.frames()) {
    if (!f.image) continue;
    const Image image = io::readImage(dir / "h" / *f.image, 3);
    EXPECT_EQ(image.width, 160);
    EXPECT_EQ(image.height, 120);
  }
}

TEST(Simulator, AppearanceOptionsAreValidated) {
  SimulatorOptions o = SimulatorOptions::preset(Preset::kTiny);
  o.appearance.frames = true;
  EXPECT_THROW(o.validate(), OptionError);  // frames without a root
  o.appearance.frames = false;
  o.appearance.root = "somewhere";
  o.appearance.crop.size_px = 2;
  EXPECT_THROW(o.validate(), OptionError);
  o.appearance.crop.size_px = 64;
  o.appearance.split = {7, 1};
  EXPECT_THROW(o.validate(), OptionError);  // one home: no test homes left
  o.homes = 2;
  EXPECT_NO_THROW(o.validate());
  TempDir dir;
  o.appearance.root = dir / "missing";
  EXPECT_DATA_ERROR((void)simulateDataset(o, dir / "out", false, false, 1), "missing",
                    "not a folder");
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Simulator, PresetsAndOptions) {
  for (const auto p : {Preset::kTiny, Preset::kDemo, Preset::kPaper}) {
    EXPECT_EQ(parsePreset(toString(p)), p);
    EXPECT_NO_THROW(SimulatorOptions::preset(p).validate());
  }
  EXPECT_FALSE(parsePreset("huge"));
  EXPECT_EQ(SimulatorOptions::preset(Preset::kPaper).homes, 300);
  SimulatorOptions o;
  o.homes = 0;
  EXPECT_THROW(o.validate(), OptionError);
  o = SimulatorOptions();
  o.frame_rate_hz = -1;
  EXPECT_THROW(o.validate(), OptionError);
  o = SimulatorOptions();
  o.perturbation.rotation_deg = {0, 90, 0};
  EXPECT_THROW(o.validate(), OptionError);
  o = SimulatorOptions();
  o.camera.K(0, 0) = -1;
  EXPECT_THROW(o.validate(), OptionError);
  EXPECT_EQ(homeName(0), "home_0001");
  EXPECT_EQ(homeName(41), "home_0042");
}

}  // namespace
}  // namespace voxmatch::sim
