#pragma once
// The simulated object detector. A box is the tight image bound of the visible part of an
// object — sampled surface points that face the camera, are not hidden by walls, furniture
// or other objects, and lie in front of the camera — clipped at the image border. Whether the
// detector fires falls with distance (beyond half the range), occlusion and truncation, and
// small size; fired boxes
// get size-proportional jitter, a score and, sometimes, a look-alike label. False positives
// come at random and, repeatedly, from fixed false-positive sites of the scene.

#include <optional>
#include <vector>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/episode.hpp"
#include "voxmatch/sim/random.hpp"
#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

struct DetectorOptions {
  double range_m = 1.5;               ///< no detection of objects farther than this
  double max_probability = 0.19;      ///< chance to fire on a near, fully visible object
  double min_visible_fraction = 0.2;  ///< below this share of its camera-facing surface: missed
  double min_box_px = 8.0;            ///< boxes smaller than this (either side) are missed
  double box_jitter = 0.04;           ///< σ of each edge as a fraction of the box's width/height
  double label_confusion = 0.04;      ///< chance of a look-alike class label
  double score_noise = 0.05;          ///< σ of the score
  double random_false_positive_rate = 0.002;  ///< random false boxes per frame
  double site_false_positive_rate = 0.08;     ///< chance a visible false-positive site fires
  int max_samples_per_edge = 5;  ///< surface sampling density (2–9 points per face edge)

  /// Throws OptionError naming the field: probabilities outside [0, 1], a range outside
  /// (0, 20] m, negative sizes or jitter, samples outside 2–9.
  void validate() const;
};

/// The visible part of an object as seen by one camera.
struct VisiblePart {
  Box box_px;               ///< bound of visible samples, clipped to the image
  double visible_fraction;  ///< visible / camera-facing samples
  int visible_samples = 0;
  int facing_samples = 0;
  bool truncated = false;  ///< some unoccluded facing sample fell outside the image
};

/// Surroundings of one camera position that can hide objects: walls and the boxes of
/// furniture and objects within `radius_m` (floor distance) of it.
class Occluders {
 public:
  Occluders(const Scene& scene, const Eigen::Vector3d& camera_in_world, double radius_m);
  /// Whether the segment from the camera to p is blocked (by a wall, a furniture part or an
  /// object part other than where p itself lies).
  [[nodiscard]] bool blocked(const Eigen::Vector3d& camera_in_world,
                             const Eigen::Vector3d& p_in_world) const;

 private:
  std::vector<const Wall*> walls_;
  std::vector<const OrientedBox*> boxes_;
};

/// Where `parts` show in the image, or std::nullopt when no sample is visible. Deterministic.
[[nodiscard]] std::optional<VisiblePart> visiblePart(const std::vector<OrientedBox>& parts,
                                                     const Camera& camera,
                                                     const Eigen::Isometry3d& world_from_camera,
                                                     const Occluders& occluders,
                                                     int max_samples_per_edge);

/// One detection of the simulated detector.
struct SimulatedDetection {
  Box box_px;
  double score = 0.0;
  ObjectClass label = ObjectClass::kToy;
  ObjectId object_id = kFalsePositiveObject;  ///< -1 for false positives
};

/// Runs the detector on one frame seen by `camera` (the true one) at `world_from_camera`.
[[nodiscard]] std::vector<SimulatedDetection> detectFrame(
    const Scene& scene, const Camera& camera, const Eigen::Isometry3d& world_from_camera,
    const DetectorOptions& options, Rng& rng);

}  // namespace voxmatch::sim
