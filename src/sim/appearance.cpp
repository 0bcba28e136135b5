#include "voxmatch/sim/appearance.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <tuple>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/csv.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/io/text.hpp"

namespace voxmatch::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr std::uintmax_t kMaxImageBytes = 16u << 20;

// Natural order of instance names within a category: shorter names first (car2 < car11),
// then by text.
bool naturalLess(const std::string& a, const std::string& b) {
  return a.size() != b.size() ? a.size() < b.size() : a < b;
}

// A path of views.csv, resolved against the root: relative, and not leaving the root.
fs::path resolveInRoot(const fs::path& root, const std::string& text, const fs::path& csv,
                       std::size_t line, const char* column) {
  const fs::path relative(text);
  if (text.empty() || relative.is_absolute()) {
    throw DataError(csv, line, std::string(column) + ": must be a path relative to the root", text);
  }
  for (const auto& part : relative) {
    if (part == "..") {
      throw DataError(csv, line, std::string(column) + ": must not leave the root", text);
    }
  }
  return root / relative;
}

Image readImage(const fs::path& file, int channels, const fs::path& csv, std::size_t line,
                const char* column) {
  try {
    return io::readImage(file, channels, kMaxImageBytes);
  } catch (const DataError& e) {
    throw DataError(csv, line, std::string(column) + ": " + e.message(), file.string());
  }
}

PixelRect maskBounds(const Image& mask) {
  int x0 = mask.width, y0 = mask.height, x1 = -1, y1 = -1;
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      if (mask.at(x, y) == 0) continue;
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  }
  if (x1 < 0) return {};
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

}  // namespace

std::optional<std::size_t> appearanceCategoryIndex(std::string_view category) {
  for (std::size_t i = 0; i < kAppearanceCategories.size(); ++i) {
    if (kAppearanceCategories[i] == category) return i;
  }
  return std::nullopt;
}

const CategorySize& categorySize(std::size_t category) {
  // Length ≥ width, height (m): toy cars and animals of the ETH-80 kind, real fruit and cups.
  static const std::array<CategorySize, kAppearanceCategories.size()> kSizes = {{
      {{0.07, 0.07, 0.065}, {0.09, 0.09, 0.085}},  // apple
      {{0.10, 0.045, 0.04}, {0.15, 0.07, 0.06}},   // car
      {{0.10, 0.04, 0.07}, {0.15, 0.06, 0.10}},    // cow
      {{0.08, 0.08, 0.08}, {0.10, 0.10, 0.10}},    // cup (handle included)
      {{0.08, 0.035, 0.06}, {0.12, 0.05, 0.09}},   // dog
      {{0.10, 0.035, 0.09}, {0.15, 0.05, 0.13}},   // horse
      {{0.06, 0.06, 0.08}, {0.08, 0.08, 0.10}},    // pear
      {{0.06, 0.06, 0.05}, {0.08, 0.08, 0.07}},    // tomato
  }};
  return kSizes.at(category);
}

Eigen::Vector3d viewDirection(double elevation_deg, double azimuth_deg) {
  const double e = elevation_deg * kDegToRad;
  const double a = azimuth_deg * kDegToRad;
  // Azimuth 0 on the object's +y side, turning counter-clockwise (towards −x) seen from above.
  return {-std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}

std::size_t AppearanceInstance::nearestView(const Eigen::Vector3d& direction_in_object) const {
  const Eigen::Vector3d d = direction_in_object.normalized();
  std::size_t best = 0;
  double best_cos = -2.0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const double c = views[i].direction_in_object.dot(d);
    if (c > best_cos) {
      best_cos = c;
      best = i;
    }
  }
  return best;
}

AppearanceLibrary AppearanceLibrary::load(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw DataError(root, 0, "appearance root: not a folder (the ETH-80 folder, with views.csv)");
  }
  const fs::path csv = root / "views.csv";
  if (!fs::is_regular_file(csv, ec)) {
    throw DataError(csv, 0,
                    "missing views.csv (category,instance,elevation_deg,azimuth_deg,"
                    "image,mask)");
  }
  const io::CsvTable table = io::CsvTable::read(csv);
  const std::size_t c_category = table.column("category");
  const std::size_t c_instance = table.column("instance");
  const std::size_t c_elevation = table.column("elevation_deg");
  const std::size_t c_azimuth = table.column("azimuth_deg");
  const std::size_t c_image = table.column("image");
  const std::size_t c_mask = table.column("mask");

  // Rows are checked in order; the images of the rows before the first bad one are then
  // decoded in parallel, and the first error in row order is the one reported, as a serial
  // read would report it.
  struct Job {
    const io::CsvTable::Row* row;
    AppearanceInstance* instance;
    ObjectView view;
  };
  std::map<std::string, AppearanceInstance> by_name;
  std::set<std::tuple<std::string, double, double>> seen;
  std::vector<Job> jobs;
  std::optional<DataError> row_error;
  try {
    for (const io::CsvTable::Row& row : table.rows()) {
      const auto& f = row.fields;
      const auto category = appearanceCategoryIndex(f[c_category]);
      if (!category) {
        throw DataError(csv, row.line,
                        "category: not an ETH-80 category (apple, car, cow, cup, "
                        "dog, horse, pear, tomato)",
                        f[c_category]);
      }
      const std::string& name = f[c_instance];
      if (name.empty()) throw DataError(csv, row.line, "instance: empty");
      const double elevation = io::parseDouble(f[c_elevation], csv, row.line, "elevation_deg");
      const double azimuth = io::parseDouble(f[c_azimuth], csv, row.line, "azimuth_deg");
      if (elevation < -90.0 || elevation > 90.0) {
        throw DataError(csv, row.line, "elevation_deg: must be in [-90, 90]", f[c_elevation]);
      }
      if (azimuth < -360.0 || azimuth > 360.0) {
        throw DataError(csv, row.line, "azimuth_deg: must be in [-360, 360]", f[c_azimuth]);
      }
      if (!seen.emplace(name, elevation, azimuth).second) {
        throw DataError(csv, row.line, "duplicate view of " + name,
                        f[c_elevation] + "," + f[c_azimuth]);
      }
      auto [it, inserted] = by_name.try_emplace(name);
      AppearanceInstance& instance = it->second;
      if (inserted) {
        instance.category = *category;
        instance.name = name;
      } else if (instance.category != *category) {
        throw DataError(csv, row.line, "instance " + name + " listed under two categories",
                        f[c_category]);
      }
      Job job{&row, &instance, {}};
      job.view.elevation_deg = elevation;
      job.view.azimuth_deg = azimuth;
      job.view.direction_in_object = viewDirection(elevation, azimuth);
      jobs.push_back(std::move(job));
    }
  } catch (const DataError& e) {
    row_error = e;
  }
  std::vector<std::optional<DataError>> image_errors(jobs.size());
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
    const auto& f = jobs[i].row->fields;
    const std::size_t line = jobs[i].row->line;
    ObjectView& view = jobs[i].view;
    try {
      view.image =
          readImage(resolveInRoot(root, f[c_image], csv, line, "image"), 3, csv, line, "image");
      view.mask =
          readImage(resolveInRoot(root, f[c_mask], csv, line, "mask"), 1, csv, line, "mask");
      if (view.mask.width != view.image.width || view.mask.height != view.image.height) {
        throw DataError(csv, line, "mask: not the size of its image", f[c_mask]);
      }
      // Masks come as 1-bit or 8-bit images: any non-zero value is the object.
      for (std::uint8_t& v : view.mask.pixels) v = v != 0 ? 255 : 0;
      view.mask_bounds = maskBounds(view.mask);
      if (view.mask_bounds.width == 0) {
        throw DataError(csv, line, "mask: no object pixel", f[c_mask]);
      }
    } catch (const DataError& e) {
      image_errors[i] = e;
    }
  });
  for (const auto& error : image_errors) {
    if (error) throw *error;
  }
  if (row_error) throw *row_error;
  for (Job& job : jobs) job.instance->views.push_back(std::move(job.view));

  AppearanceLibrary library;
  library.root_ = root;
  std::vector<AppearanceInstance> all;
  for (auto& [name, instance] : by_name) all.push_back(std::move(instance));
  std::sort(all.begin(), all.end(), [](const AppearanceInstance& a, const AppearanceInstance& b) {
    return a.category != b.category ? a.category < b.category : naturalLess(a.name, b.name);
  });
  for (std::size_t i = 0; i < all.size(); ++i) {
    auto& list = library.by_category_[all[i].category];
    list.push_back(i);
    all[i].number = static_cast<int>(list.size());
  }
  for (std::size_t c = 0; c < kAppearanceCategories.size(); ++c) {
    if (library.by_category_[c].empty()) {
      throw DataError(csv, 0, "no instance of category " + std::string(kAppearanceCategories[c]));
    }
  }
  library.instances_ = std::move(all);
  return library;
}

int AppearanceLibrary::maxInstanceNumber() const {
  std::size_t most = 0;
  for (const auto& list : by_category_) most = std::max(most, list.size());
  return static_cast<int>(most);
}

const AppearanceInstance* AppearanceLibrary::find(std::string_view name) const {
  for (const AppearanceInstance& instance : instances_) {
    if (instance.name == name) return &instance;
  }
  return nullptr;
}

std::optional<InstanceSplit> InstanceSplit::parse(std::string_view text) {
  InstanceSplit split;
  char extra = 0;
  const std::string s(text);
  if (std::sscanf(s.c_str(), "%d:%d%c", &split.train_instances, &split.train_homes, &extra) != 2) {
    return std::nullopt;
  }
  return split;
}

void InstanceSplit::validate(int max_instance_number) const {
  if (train_instances < 0 || train_homes < 0) {
    throw OptionError("instance_split", "INSTANCES:HOMES must not be negative",
                      std::to_string(train_instances) + ":" + std::to_string(train_homes));
  }
  if (enabled() && (train_instances < 1 || train_instances >= max_instance_number)) {
    throw OptionError("instance_split",
                      "the training instances must be 1 to " +
                          std::to_string(max_instance_number - 1) +
                          " so that both sides keep instances",
                      std::to_string(train_instances));
  }
}

void assignInstances(Scene& scene, const AppearanceLibrary& library, const InstanceSplit& split,
                     int home_index, Rng& rng) {
  const bool train_home = home_index < split.train_homes;
  std::vector<const OrientedBox*> solid;
  for (const Furniture& f : scene.furniture) {
    for (const OrientedBox& part : f.parts) {
      if (part.z_min < 0.15) solid.push_back(&part);
    }
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    SceneObject& object = scene.objects[i];
    const std::size_t category = static_cast<std::size_t>(
        rng.integer(0, static_cast<std::int64_t>(kAppearanceCategories.size()) - 1));
    std::vector<std::size_t> allowed;
    for (const std::size_t index : library.instancesOf(category)) {
      const int number = library.instances()[index].number;
      if (!split.enabled() || (number <= split.train_instances) == train_home) {
        allowed.push_back(index);
      }
    }
    const AppearanceInstance& instance = library.instances()[allowed[static_cast<std::size_t>(
        rng.integer(0, static_cast<std::int64_t>(allowed.size()) - 1))]];
    const CategorySize& range = categorySize(category);
    Eigen::Vector3d size;
    for (int k = 0; k < 3; ++k) size[k] = rng.uniform(range.size_min[k], range.size_max[k]);
    if (range.size_min.x() == range.size_min.y() && range.size_max.x() == range.size_max.y()) {
      size.y() = size.x();  // round fruit and cups
    }
    OrientedBox box = object.extent;
    box.z_min = 0.0;
    // Shrink (keeping the proportions, at most six times) while the new footprint overlaps
    // another object (resized or still to come) or a furniture part near the floor.
    for (int attempt = 0; attempt < 6; ++attempt) {
      box.half_extent = 0.5 * size.head<2>();
      box.z_max = size.z();
      bool clear = true;
      for (std::size_t j = 0; j < scene.objects.size() && clear; ++j) {
        if (j != i && footprintsOverlap(box, scene.objects[j].extent, 0.0)) clear = false;
      }
      for (const OrientedBox* part : solid) {
        if (clear && footprintsOverlap(box, *part, 0.0)) clear = false;
      }
      if (clear) break;
      size *= 0.85;
    }
    object.extent = box;
    object.parts = {box};
    object.appearance =
        ObjectAppearance{std::string(kAppearanceCategories[category]), instance.name};
  }
}

}  // namespace voxmatch::sim
