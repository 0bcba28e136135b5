#include "voxmatch/sim/simulator.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <numbers>

#include "voxmatch/core/error.hpp"
#include "voxmatch/core/threads.hpp"
#include "voxmatch/core/transform.hpp"
#include "voxmatch/io/atomic_file.hpp"
#include "voxmatch/io/camera_yaml.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/io/session.hpp"
#include "voxmatch/io/text.hpp"
#include "voxmatch/io/trajectory_io.hpp"
#include "voxmatch/sim/plot.hpp"
#include "voxmatch/sim/renderer.hpp"
#include "voxmatch/sim/scene_io.hpp"

namespace voxmatch::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Independent random streams of one home, so that changing the detector does not move the
// furniture.
enum Stream : std::uint64_t {
  kSceneStream = 0,
  kNoiseStream = 1,
  kDetectorStream = 2,
  kAppearanceStream = 3
};

Rng stream(const SimulatorOptions& o, int home, Stream s) {
  return Rng::forStream(o.seed, static_cast<std::uint64_t>(home) * 8 + s);
}

// The categories a detector takes a category for (by index in kAppearanceCategories).
const std::vector<std::size_t>& lookAlikes(std::size_t category) {
  // apple, car, cow, cup, dog, horse, pear, tomato
  static const std::array<std::vector<std::size_t>, kAppearanceCategories.size()> kLookAlikes = {
      {{6, 7}, {}, {5, 4}, {}, {2, 5}, {2, 4}, {0, 7}, {0, 6}}};
  return kLookAlikes.at(category);
}

std::string categoryLabel(const SceneObject& object, ObjectClass detector_label, Rng& rng) {
  const std::size_t category = *appearanceCategoryIndex(object.appearance->category);
  const auto& others = lookAlikes(category);
  if (detector_label == object.object_class || others.empty()) {
    return std::string(kAppearanceCategories[category]);
  }
  return std::string(kAppearanceCategories[others[static_cast<std::size_t>(
      rng.integer(0, static_cast<std::int64_t>(others.size()) - 1))]]);
}

std::string frameImageName(FrameId frame) {
  char name[48];
  std::snprintf(name, sizeof(name), "images/%06lld.png", static_cast<long long>(frame.value()));
  return name;
}

}  // namespace

void AppearanceOptions::validate() const {
  crop.validate();
  if (split.train_instances < 0 || split.train_homes < 0) {
    throw OptionError(
        "instance_split", "INSTANCES:HOMES must not be negative",
        std::to_string(split.train_instances) + ":" + std::to_string(split.train_homes));
  }
  if (frames && !enabled()) {
    throw OptionError("appearance.frames", "frames are rendered only with an appearance root");
  }
}

std::string_view toString(Preset preset) {
  switch (preset) {
    case Preset::kTiny:
      return "tiny";
    case Preset::kDemo:
      return "demo";
    case Preset::kPaper:
      return "paper";
  }
  return "demo";
}

std::optional<Preset> parsePreset(std::string_view text) {
  for (const auto p : {Preset::kTiny, Preset::kDemo, Preset::kPaper}) {
    if (toString(p) == text) return p;
  }
  return std::nullopt;
}

Eigen::Isometry3d ExtrinsicPerturbation::apply(const Eigen::Isometry3d& body_from_camera) const {
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(rotation_deg.z() * kDegToRad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(rotation_deg.y() * kDegToRad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rotation_deg.x() * kDegToRad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  Eigen::Isometry3d out = body_from_camera;
  out.linear() = r * body_from_camera.linear();
  out.translation() = body_from_camera.translation() + translation_m;
  return out;
}

void ExtrinsicPerturbation::validate() const {
  if (!rotation_deg.allFinite() || rotation_deg.cwiseAbs().maxCoeff() > 45.0) {
    throw OptionError("perturbation.rotation_deg", "each angle must be within ±45°");
  }
  if (!translation_m.allFinite() || translation_m.cwiseAbs().maxCoeff() > 0.5) {
    throw OptionError("perturbation.translation_m", "each offset must be within ±0.5 m");
  }
}

Camera vacuumCamera() {
  Camera c;
  c.width_px = 640;
  c.height_px = 480;
  c.K << 320, 0, 320, 0, 320, 240, 0, 0, 1;
  c.distortion_model = DistortionModel::kPlumbBob;
  c.distortion = {-0.04, 0.008, 0.0, 0.0, 0.0};
  // Optical axis along body x, image x along body −y, image y along body −z.
  c.body_from_camera =
      makeRigid(Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5), Eigen::Vector3d(0.16, 0.0, 0.08));
  return c;
}

SimulatorOptions SimulatorOptions::preset(Preset preset) {
  SimulatorOptions o;
  switch (preset) {
    case Preset::kTiny:
      o.homes = 1;
      o.home.min_rooms = o.home.max_rooms = 1;
      o.home.room_area_min_m2 = 9.0;
      o.home.room_area_max_m2 = 10.0;
      o.home.clutter = ClutterLevel::kNormal;
      o.home.false_positive_sites_max = 1;
      break;
    case Preset::kDemo:
      o.homes = 1;
      o.home.min_rooms = o.home.max_rooms = 4;
      o.home.room_area_min_m2 = 12.0;
      o.home.room_area_max_m2 = 16.0;
      o.home.clutter = ClutterLevel::kCluttered;
      break;
    case Preset::kPaper:
      o.homes = 300;
      o.home.min_rooms = 3;
      o.home.max_rooms = 6;
      o.home.room_area_min_m2 = 12.0;
      o.home.room_area_max_m2 = 20.0;
      o.home.clutter = ClutterLevel::kMixed;
      break;
  }
  return o;
}

void SimulatorOptions::validate() const {
  if (homes < 1 || homes > kMaxHomes) {
    throw OptionError("homes", "must be in [1, " + std::to_string(kMaxHomes) + "]",
                      std::to_string(homes));
  }
  if (!std::isfinite(frame_rate_hz) || !(frame_rate_hz > 0.0) || frame_rate_hz > 100.0) {
    throw OptionError("frame_rate_hz", "must be in (0, 100]", io::formatDouble(frame_rate_hz));
  }
  try {
    camera.validate();
  } catch (const std::invalid_argument& e) {
    throw OptionError("camera", "invalid camera", e.what());
  }
  perturbation.validate();
  home.validate();
  coverage.validate();
  detector.validate();
  pose_noise.validate();
  appearance.validate();
  if (appearance.split.enabled() && appearance.split.train_homes >= homes) {
    throw OptionError(
        "instance_split", "the training homes must leave at least one home",
        std::to_string(appearance.split.train_homes) + " of " + std::to_string(homes));
  }
}

std::string homeName(int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "home_%04d", index + 1);
  return name;
}

SimulatedHome simulateHome(const SimulatorOptions& options, int index,
                           const AppearanceLibrary* library) {
  options.validate();
  Rng scene_rng = stream(options, index, kSceneStream);
  Rng noise_rng = stream(options, index, kNoiseStream);
  Rng detector_rng = stream(options, index, kDetectorStream);
  Rng appearance_rng = stream(options, index, kAppearanceStream);

  Scene scene = generateHome(options.home, scene_rng);
  if (library) {
    options.appearance.split.validate(library->maxInstanceNumber());
    assignInstances(scene, *library, options.appearance.split, index, appearance_rng);
  }
  const auto waypoints = planCoverage(scene, options.coverage);
  Trajectory truth = driveWaypoints(waypoints, options.coverage, options.frame_rate_hz);
  Trajectory logged = addPoseNoise(truth, options.pose_noise, noise_rng);
  Camera true_camera = options.camera;
  true_camera.body_from_camera = options.perturbation.apply(options.camera.body_from_camera);

  std::vector<Frame> frames;
  std::vector<Detection> detections;
  std::vector<int> true_class;
  frames.reserve(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const FrameId frame_id(static_cast<std::int64_t>(i));
    frames.push_back({frame_id, truth.timestamps()[i], logged.poses()[i], {}});
    const Eigen::Isometry3d world_from_camera = truth.poses()[i] * true_camera.body_from_camera;
    for (const SimulatedDetection& d :
         detectFrame(scene, true_camera, world_from_camera, options.detector, detector_rng)) {
      Detection det;
      det.id = DetectionId(static_cast<std::int64_t>(detections.size()));
      det.frame_id = frame_id;
      det.box_px = d.box_px;
      det.score = d.score;
      det.label = std::string(toString(d.label));
      if (library) {
        det.label =
            d.object_id == kFalsePositiveObject
                ? std::string(kAppearanceCategories[static_cast<std::size_t>(d.label) %
                                                    kAppearanceCategories.size()])
                : categoryLabel(scene.objects[static_cast<std::size_t>(d.object_id.value())],
                                d.label, appearance_rng);
      }
      det.object_id = d.object_id;
      detections.push_back(std::move(det));
      true_class.push_back(
          d.object_id == kFalsePositiveObject
              ? -1
              : static_cast<int>(
                    scene.objects[static_cast<std::size_t>(d.object_id.value())].object_class));
    }
    if (library && options.appearance.frames && !detections.empty() &&
        detections.back().frame_id == frame_id) {
      frames.back().image = frameImageName(frame_id);
    }
  }
  SimulatedHome home{
      std::move(scene),
      Episode(homeName(index), options.camera, std::move(frames), std::move(detections)),
      std::move(logged),
      std::move(truth),
      std::move(true_camera),
      std::move(true_class)};
  return home;
}

void writeHome(const std::filesystem::path& folder, const SimulatedHome& home, bool plot) {
  io::writeCamera(folder / "camera.yaml", home.episode.camera());
  io::writeCamera(folder / "camera_true.yaml", home.true_camera);
  io::writeTumTrajectory(folder / "trajectory.txt", home.logged);
  io::writeTumTrajectory(folder / "trajectory_true.txt", home.truth);
  io::writeFileAtomically(folder / "frames.csv", io::formatFramesCsv(home.episode));
  io::writeFileAtomically(folder / "detections.csv", io::formatDetectionsCsv(home.episode));
  io::writeFileAtomically(folder / "objects.csv", formatObjectsCsv(home.scene));
  io::writeFileAtomically(folder / "scene.json", formatSceneJson(home.scene));
  if (plot) plotHome(folder / "home.png", home.scene, &home.truth, &home.logged);
}

void renderHomeImages(const std::filesystem::path& folder, const SimulatedHome& home,
                      const AppearanceLibrary& library, const SimulatorOptions& options,
                      int index) {
  const Episode& episode = home.episode;
  const SceneRenderer renderer(home.scene, &library, options.seed * 1000003ULL + 17ULL * index);
  const auto& detections = episode.detections();
  const auto world_from_camera = [&](FrameId frame) {
    return home.truth.poses()[*episode.frameIndex(frame)] * home.true_camera.body_from_camera;
  };
  std::filesystem::create_directories(folder / "crops");
  tbb::parallel_for(std::size_t{0}, detections.size(), [&](std::size_t i) {
    const Detection& d = detections[i];
    const Image crop = renderCrop(renderer, home.true_camera, world_from_camera(d.frame_id),
                                  d.box_px, options.appearance.crop,
                                  framePhotometric(options.seed, index, d.frame_id.value()));
    io::writeStagedFile(folder / "crops" / (std::to_string(d.id.value()) + ".png"),
                        io::encodePng(crop, io::PngCompression::kStored));
  });
  std::vector<const Frame*> with_image;
  for (const Frame& f : episode.frames()) {
    if (f.image) with_image.push_back(&f);
  }
  if (with_image.empty()) return;
  std::filesystem::create_directories(folder / "images");
  tbb::parallel_for(std::size_t{0}, with_image.size(), [&](std::size_t i) {
    const Frame& f = *with_image[i];
    io::writeStagedFile(
        folder / *f.image,
        io::encodePng(renderer.renderFrame(home.true_camera, world_from_camera(f.id),
                                           framePhotometric(options.seed, index, f.id.value()))));
  });
}

DatasetSummary simulateDataset(const SimulatorOptions& options, const std::filesystem::path& out,
                               bool replace_existing, bool plot, int threads,
                               const std::function<void(int, int)>& progress) {
  options.validate();
  std::optional<AppearanceLibrary> library;
  if (options.appearance.enabled()) {
    library = AppearanceLibrary::load(options.appearance.root);
    options.appearance.split.validate(library->maxInstanceNumber());
  }
  io::StagedFolder staged(out, replace_existing);
  std::atomic<std::size_t> frames{0}, detections{0}, objects{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  tbb::task_arena arena(workerThreads(threads));
  arena.execute([&] {
    tbb::parallel_for(0, options.homes, [&](int index) {
      const SimulatedHome home = simulateHome(options, index, library ? &*library : nullptr);
      const auto folder = staged.path() / homeName(index);
      std::filesystem::create_directories(folder);
      writeHome(folder, home, plot);
      if (library) renderHomeImages(folder, home, *library, options, index);
      frames += home.episode.frames().size();
      detections += home.episode.detections().size();
      objects += home.scene.objects.size();
      const int finished = ++done;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(finished, options.homes);
      }
    });
  });
  staged.commit();
  return {options.homes, frames.load(), detections.load(), objects.load()};
}

}  // namespace voxmatch::sim
