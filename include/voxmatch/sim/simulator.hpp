#pragma once
// The simulator: synthetic robot-vacuum episodes with ground truth, one home per episode.
//
// Per home: generateHome() → planCoverage() + driveWaypoints() (the true trajectory) →
// addPoseNoise() (the logged, VSLAM-like one) → detectFrame() on every frame, seen by the
// true camera (the nominal one, perturbed when asked) from the true poses. Each home uses its
// own random stream of the seed, so a dataset is the same whatever the number of threads.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/episode.hpp"
#include "voxmatch/core/trajectory.hpp"
#include "voxmatch/io/crops.hpp"
#include "voxmatch/sim/appearance.hpp"
#include "voxmatch/sim/coverage.hpp"
#include "voxmatch/sim/detector.hpp"
#include "voxmatch/sim/home.hpp"
#include "voxmatch/sim/pose_noise.hpp"

namespace voxmatch::sim {

/// `tiny`: one small room, for tests (well under a second). `demo`: one cluttered home of
/// four rooms (a second). `paper`: 300 homes of 3–6 rooms at mixed clutter, about the size
/// of the paper's training set (~262k detections).
enum class Preset { kTiny, kDemo, kPaper };
[[nodiscard]] std::string_view toString(Preset preset);
[[nodiscard]] std::optional<Preset> parsePreset(std::string_view text);

/// A mounting error: the camera really sits at body_from_camera rotated by roll, pitch, yaw
/// (degrees, about the body's x, y, z axes through the camera's own position, applied in
/// that order: R = Rz(yaw) Ry(pitch) Rx(roll)) and shifted by `translation_m` (body frame).
struct ExtrinsicPerturbation {
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();

  [[nodiscard]] bool isZero() const {
    return rotation_deg.isZero(0.0) && translation_m.isZero(0.0);
  }
  /// The true body_from_camera for a nominal one.
  [[nodiscard]] Eigen::Isometry3d apply(const Eigen::Isometry3d& body_from_camera) const;
  /// Throws OptionError naming the field: an angle beyond ±45° or an offset beyond ±0.5 m (or
  /// not finite).
  void validate() const;
};

/// The forward camera of a robot vacuum: 640×480, ~90° horizontal field of view (fx = 320),
/// slight barrel distortion, 8 cm above the floor at the front of a 34 cm robot, looking
/// straight ahead. The same rig ships as calib/vacuum_640x480.yaml.
[[nodiscard]] Camera vacuumCamera();

/// Pixels for every detection (simulate --appearance): clutter objects become instances of
/// the image set at `root`, every detection gets a crop rendered through its box, and
/// `frames` also renders whole frames.
/// The most homes one dataset may have.
inline constexpr int kMaxHomes = 100'000;

struct AppearanceOptions {
  std::filesystem::path root;  ///< the image set's folder (views.csv); empty: no appearance
  InstanceSplit split;
  io::CropOptions crop;
  /// Render the frames that hold a detection to images/FRAME_ID.png (frames.csv names them).
  bool frames = false;

  [[nodiscard]] bool enabled() const { return !root.empty(); }
  /// Throws OptionError naming the field: bad crop options, a negative split, frames
  /// without a root.
  void validate() const;
};

struct SimulatorOptions {
  std::uint64_t seed = 1;
  int homes = 1;
  double frame_rate_hz = 10.0;
  /// The nominal camera, logged in camera.yaml.
  Camera camera = vacuumCamera();
  ExtrinsicPerturbation perturbation;
  HomeOptions home;
  CoverageOptions coverage;
  DetectorOptions detector;
  PoseNoiseOptions pose_noise;
  AppearanceOptions appearance;

  [[nodiscard]] static SimulatorOptions preset(Preset preset);
  /// Throws OptionError naming the field (and validates every nested option struct):
  /// homes outside 1–100000, a frame rate outside (0, 100] Hz, an invalid camera, a
  /// perturbation above 45° or 0.5 m.
  void validate() const;
};

/// One simulated home and its episode.
struct SimulatedHome {
  Scene scene;
  Episode episode;     ///< frames at the logged poses, detections with object_id
  Trajectory logged;   ///< what trajectory.txt holds
  Trajectory truth;    ///< trajectory_true.txt
  Camera true_camera;  ///< camera_true.yaml (the nominal one unless perturbed)
  /// The true scene class of each detection's object (label may be confused; with appearance
  /// the label is a category and this the class the object was placed as); -1 entries for
  /// false positives. Same order as episode.detections().
  std::vector<int> true_class;
};

/// The episode name of home `index` (0-based): home_0001, home_0002, …
[[nodiscard]] std::string homeName(int index);

/// Simulates home `index` (0-based) of a dataset. Deterministic in (options, index) and the
/// library. With `library` (loaded from options.appearance.root), every clutter object is an
/// instance of it (assignInstances) and labels are its categories: a detector's confusion
/// becomes a look-alike category (apple, pear, tomato; cow, horse, dog), a false positive
/// one category by what it looks like; with options.appearance.frames the frames that hold a
/// detection name images/FRAME_ID.png. Without it, appearance options are ignored.
[[nodiscard]] SimulatedHome simulateHome(const SimulatorOptions& options, int index,
                                         const AppearanceLibrary* library = nullptr);

/// Renders a home's pixels into an existing session folder: crops/DETECTION_ID.png for every
/// detection (renderCrop: the true camera at the true pose, through the square window of its
/// box, options.crop), and, for frames that name an image, the whole frame. Deterministic:
/// runs in parallel in the caller's TBB arena and writes the same bytes for any thread count.
void renderHomeImages(const std::filesystem::path& folder, const SimulatedHome& home,
                      const AppearanceLibrary& library, const SimulatorOptions& options, int index);

/// Writes one home's session folder contents into an existing folder: camera.yaml,
/// camera_true.yaml, trajectory.txt, trajectory_true.txt, frames.csv, detections.csv,
/// objects.csv, scene.json and (when `plot`) home.png.
void writeHome(const std::filesystem::path& folder, const SimulatedHome& home, bool plot);

struct DatasetSummary {
  int homes = 0;
  std::size_t frames = 0;
  std::size_t detections = 0;
  std::size_t objects = 0;
};

/// Simulates options.homes homes into `out` (one session folder each), built under a
/// temporary name and renamed into place; with options.appearance enabled, loads the image
/// set once and renders every home's crops (and frames). `threads` ≤ 0 uses every core. `progress`
/// (may be empty) is called with (homes done, homes total) from the calling thread's perspective in
/// no particular thread. Throws DataError when `out` exists and `replace_existing` is false.
DatasetSummary simulateDataset(const SimulatorOptions& options, const std::filesystem::path& out,
                               bool replace_existing, bool plot, int threads,
                               const std::function<void(int, int)>& progress = {});

}  // namespace voxmatch::sim
