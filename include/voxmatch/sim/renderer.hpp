#pragma once
// A deterministic CPU renderer for simulated homes: what a camera sees through any window of
// its image. Rays through each output sample (supersampled when the window holds more image
// pixels than the output) meet the textured floor (per-room procedural wood, tile or
// carpet; false-positive sites as rug patterns), the ceiling, walls and furniture (boxes
// shaded by one fixed light) and the clutter objects: a view-dependent impostor (the
// instance's view nearest to the camera's direction in the object's frame, scaled to the
// object's size, centred on it, facing the camera, composited through its mask) for an
// object with appearance, a shaded box in its class colour otherwise. A per-sample depth
// buffer keeps the nearest surface, so nearer objects and furniture occlude farther ones.
// Samples outside the image area [0, width] × [0, height] are black, as a crop padded at
// the border is.

#include <cstdint>
#include <vector>

#include "voxmatch/core/camera.hpp"
#include "voxmatch/core/episode.hpp"
#include "voxmatch/core/image.hpp"
#include "voxmatch/io/crops.hpp"
#include "voxmatch/sim/appearance.hpp"
#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

/// A frame's exposure and white balance: every rendered colour is multiplied by
/// exposure × the channel's gain (B, G, R) and clamped to [0, 255].
struct Photometric {
  double exposure = 1.0;
  Eigen::Vector3d white_balance = Eigen::Vector3d::Ones();
};

/// The variation of frame `frame_index` of home `home_index` (0-based): exposure
/// exp(N(0, 0.1)) and per-channel gains exp(N(0, 0.03)), each clamped to ±2σ.
/// Deterministic in (seed, home, frame).
[[nodiscard]] Photometric framePhotometric(std::uint64_t seed, int home_index,
                                           std::int64_t frame_index);

class SceneRenderer {
 public:
  /// Keeps references: `scene` and `library` (may be null: no impostors) must outlive it.
  /// Objects whose instance the library does not hold are drawn as boxes. `texture_seed`
  /// chooses the floor materials and the colours of walls and furniture.
  SceneRenderer(const Scene& scene, const AppearanceLibrary* library, std::uint64_t texture_seed);

  /// What `camera` at `world_from_camera` sees through `window_px` (image pixels; may reach
  /// past the image) resampled to width × height, as BGR. Deterministic. Throws
  /// std::invalid_argument for an empty or non-finite window or an output size outside
  /// 1–4096 px per side.
  [[nodiscard]] Image render(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                             const Box& window_px, int width, int height,
                             const Photometric& photometric) const;

  /// The whole image at its own size.
  [[nodiscard]] Image renderFrame(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                                  const Photometric& photometric) const;

  /// An oriented box prepared for ray tests (the renderer's own representation).
  struct Solid {
    Eigen::Vector3d color;  ///< BGR in [0, 1]
    Eigen::Vector3d center;
    Eigen::Vector3d half;  ///< half sizes along the box's x, y and z
    double radius = 0.0;   ///< of its bounding sphere
    double cos_yaw = 1.0, sin_yaw = 0.0;
  };

  /// A room's floor material (the renderer's own representation).
  struct FloorLook {
    enum class Material { kWood, kTile, kCarpet };
    Material material = Material::kWood;
    Eigen::Vector3d base = Eigen::Vector3d::Zero();  ///< BGR in [0, 1]
    bool along_x = true;                             ///< planks along x (wood) or y
    double tile_m = 0.3;
    std::uint64_t hash_head = 0;  ///< of the texture seed and the room's id
  };

  /// A false-positive site's rug, prepared for floor lookups.
  struct Rug {
    Eigen::Vector2d center_xy = Eigen::Vector2d::Zero();
    Eigen::Vector2d half = Eigen::Vector2d::Zero();
    double cos_yaw = 1.0, sin_yaw = 0.0;
    Eigen::Vector3d tint = Eigen::Vector3d::Zero();  ///< added to the floor off the stripes
  };

  /// An object drawn as an impostor.
  struct Impostor {
    const SceneObject* object = nullptr;
    const AppearanceInstance* instance = nullptr;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    double cos_yaw = 1.0, sin_yaw = 0.0;
    double radius = 0.0;  ///< bounds the impostor's mask from any view
  };

 private:
  const Scene& scene_;
  const AppearanceLibrary* library_;
  std::uint64_t texture_seed_;
  std::vector<Solid> solids_;
  std::vector<Impostor> impostors_;
  std::vector<FloorLook> looks_;  ///< per room, in scene.rooms order
  std::vector<Rug> rugs_;         ///< per false-positive site, in scene order
  /// Per room: no other room's bounds meet its interior, so that a point strictly inside it
  /// is in it alone (Scene::roomAt answers it).
  std::vector<char> room_alone_;
};

/// A detection's crop as the camera's own pixels give it: the square crop window of `box`
/// (io::cropWindow) rendered at its side in image pixels (rounded, 1 … options.size_px) and,
/// when that is smaller than options.size_px, enlarged bilinearly to it (io::cutCrop), as
/// cutting the crop from the rendered frame would.
[[nodiscard]] Image renderCrop(const SceneRenderer& renderer, const Camera& camera,
                               const Eigen::Isometry3d& world_from_camera, const Box& box,
                               const io::CropOptions& options, const Photometric& photometric);

}  // namespace voxmatch::sim
