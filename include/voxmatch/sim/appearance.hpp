#pragma once
// Real object appearance for simulated homes: the ETH-80 image set (8 categories × 10
// instances, 41 views each on the upper hemisphere, with masks), read from its folder, and
// the assignment of ETH-80 instances to a home's clutter objects.
//
// An instance's views are addressed by the camera's direction in the object's own frame
// (x along its length, y along its width, z up): elevation above the floor plane and azimuth
// measured from the object's +y side (its side view, ETH-80's azimuth 0) counter-clockwise
// seen from above, so that azimuth 90° looks at the object from its −x end.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "voxmatch/core/image.hpp"
#include "voxmatch/sim/random.hpp"
#include "voxmatch/sim/scene.hpp"

namespace voxmatch::sim {

/// The ETH-80 categories, in this order everywhere (labels, colours, sizes).
inline constexpr std::array<std::string_view, 8> kAppearanceCategories = {
    "apple", "car", "cow", "cup", "dog", "horse", "pear", "tomato"};

/// Index of a category in kAppearanceCategories; std::nullopt when it is not one.
[[nodiscard]] std::optional<std::size_t> appearanceCategoryIndex(std::string_view category);

/// The real-world size range of a category (length ≥ width, height; metres), that of the
/// toys, fruit and cups ETH-80 photographs: cars 10–15 cm long, toy animals 8–15 cm, fruit
/// 6–10 cm, cups 8–10 cm (see docs/simulator.md for the table).
struct CategorySize {
  Eigen::Vector3d size_min;  ///< length, width, height
  Eigen::Vector3d size_max;
};
[[nodiscard]] const CategorySize& categorySize(std::size_t category);

/// The unit direction from an object to the camera in the object's frame for a view at
/// (elevation, azimuth) in degrees, with the convention of this header.
[[nodiscard]] Eigen::Vector3d viewDirection(double elevation_deg, double azimuth_deg);

/// A rectangle of whole pixels: columns x … x + width − 1, rows y … y + height − 1.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

/// One photograph of an instance: its colour image (BGR), its mask (one channel, 255 on the
/// object, 0 elsewhere; same size) and the tight bound of the mask.
struct ObjectView {
  double elevation_deg = 0.0;
  double azimuth_deg = 0.0;
  /// viewDirection(elevation_deg, azimuth_deg), as AppearanceLibrary::load sets it.
  Eigen::Vector3d direction_in_object = Eigen::Vector3d::UnitX();
  Image image;
  Image mask;
  PixelRect mask_bounds;
};

/// One physical object of the set, with every view views.csv lists for it.
struct AppearanceInstance {
  std::size_t category = 0;  ///< index in kAppearanceCategories
  std::string name;          ///< views.csv's instance, e.g. car3
  int number = 0;            ///< 1-based rank within its category (natural order of names)
  std::vector<ObjectView> views;

  /// Index of the view whose direction_in_object is nearest in angle to
  /// `direction_in_object` (need not be unit length; not zero); ties go to the earlier view
  /// of views.csv.
  [[nodiscard]] std::size_t nearestView(const Eigen::Vector3d& direction_in_object) const;
};

/// The image set. Immutable once loaded; safe to share between threads.
class AppearanceLibrary {
 public:
  /// Reads `root`/views.csv (category,instance,elevation_deg,azimuth_deg,image,mask; paths
  /// relative to root) and every image and mask it names. Throws DataError naming views.csv
  /// and the line for: a missing root or views.csv, a category that is not an ETH-80 one, an
  /// empty instance name, an instance listed under two categories, an elevation outside
  /// [−90, 90] or an azimuth outside [−360, 360] (or not a number), a path that is absolute
  /// or leaves the root, an image or mask that is not a regular file of at most 16 MiB or
  /// cannot be decoded, a mask of another size than its image or with no object pixel, a
  /// duplicate (instance, elevation, azimuth); and when a category has no instance at all.
  [[nodiscard]] static AppearanceLibrary load(const std::filesystem::path& root);

  [[nodiscard]] const std::filesystem::path& root() const { return root_; }
  /// Instances ordered by category, then number.
  [[nodiscard]] const std::vector<AppearanceInstance>& instances() const { return instances_; }
  /// Indices into instances() of one category, by number.
  [[nodiscard]] const std::vector<std::size_t>& instancesOf(std::size_t category) const {
    return by_category_.at(category);
  }
  /// The instance of a name; nullptr when the library has none.
  [[nodiscard]] const AppearanceInstance* find(std::string_view name) const;
  /// The largest instance number of any category (10 for ETH-80).
  [[nodiscard]] int maxInstanceNumber() const;

 private:
  std::filesystem::path root_;
  std::vector<AppearanceInstance> instances_;
  std::array<std::vector<std::size_t>, kAppearanceCategories.size()> by_category_;
};

/// Which instances a home may show: homes 1 … `train_homes` take instances numbered
/// 1 … `train_instances` of each category, the other homes the higher numbers. The default
/// (train_homes 0) puts every instance in every home.
struct InstanceSplit {
  int train_instances = 0;
  int train_homes = 0;

  [[nodiscard]] bool enabled() const { return train_homes > 0; }
  /// Parses "INSTANCES:HOMES", e.g. "7:8"; std::nullopt when malformed.
  [[nodiscard]] static std::optional<InstanceSplit> parse(std::string_view text);
  /// Throws OptionError naming instance_split: a negative field, or (when enabled)
  /// train_instances outside [1, max_instance_number − 1] so that both sides keep instances.
  void validate(int max_instance_number) const;
};

/// Makes every clutter object of `scene` an instance of `library`: a category drawn
/// uniformly, an instance of it drawn uniformly among those the split allows for home
/// `home_index` (0-based), a size drawn in the category's range, shrunk where that would
/// overlap a neighbour (the footprint keeps its centre and heading; cables become one box).
/// Deterministic in the random stream. Furniture, walls and false-positive sites are kept.
void assignInstances(Scene& scene, const AppearanceLibrary& library, const InstanceSplit& split,
                     int home_index, Rng& rng);

}  // namespace voxmatch::sim
