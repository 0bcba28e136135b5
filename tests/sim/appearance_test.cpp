#include "voxmatch/sim/appearance.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "test_util.hpp"
#include "voxmatch/io/image_io.hpp"
#include "voxmatch/sim/home.hpp"

namespace voxmatch::sim {
namespace {

using test::TempDir;

TEST(Appearance, LoadsTheFixtureInCategoryAndNaturalOrder) {
  TempDir dir;
  test::writeAppearanceFixture(dir.path(), 3);
  const AppearanceLibrary library = AppearanceLibrary::load(dir.path());
  ASSERT_EQ(library.instances().size(), 24u);
  EXPECT_EQ(library.maxInstanceNumber(), 3);
  for (std::size_t c = 0; c < kAppearanceCategories.size(); ++c) {
    const auto& list = library.instancesOf(c);
    ASSERT_EQ(list.size(), 3u);
    for (std::size_t k = 0; k < list.size(); ++k) {
      const AppearanceInstance& instance = library.instances()[list[k]];
      EXPECT_EQ(instance.category, c);
      EXPECT_EQ(instance.number, static_cast<int>(k) + 1);
      EXPECT_EQ(instance.name, std::string(kAppearanceCategories[c]) + std::to_string(k + 1));
      ASSERT_EQ(instance.views.size(), 5u);
      // The mask is the centre 8×8 square; 1-bit values read as 255.
      const ObjectView& v = instance.views[0];
      EXPECT_EQ(v.mask_bounds.x, 4);
      EXPECT_EQ(v.mask_bounds.y, 4);
      EXPECT_EQ(v.mask_bounds.width, 8);
      EXPECT_EQ(v.mask_bounds.height, 8);
      EXPECT_EQ(v.mask.at(5, 5), 255);
      EXPECT_EQ(v.mask.at(0, 0), 0);
    }
  }
  EXPECT_NE(library.find("cow2"), nullptr);
  EXPECT_EQ(library.find("cow9"), nullptr);
}

TEST(Appearance, NaturalOrderPutsTwoBeforeEleven) {
  TempDir dir;
  test::writeAppearanceFixture(dir.path(), 1);
  // Add car11 and car2 to the fixture's car1, listed out of order.
  std::string csv = test::readText(dir / "views.csv");
  for (const char* name : {"car11", "car2"}) {
    csv += std::string("car,") + name + ",0,0,car/car1/0-0.png,car/car1/0-0-mask.png\n";
  }
  test::writeText(dir / "views.csv", csv);
  const AppearanceLibrary library = AppearanceLibrary::load(dir.path());
  const auto& cars = library.instancesOf(1);
  ASSERT_EQ(cars.size(), 3u);
  EXPECT_EQ(library.instances()[cars[0]].name, "car1");
  EXPECT_EQ(library.instances()[cars[1]].name, "car2");
  EXPECT_EQ(library.instances()[cars[2]].name, "car11");
  EXPECT_EQ(library.instances()[cars[2]].number, 3);
}

TEST(Appearance, ViewDirectionFollowsTheConvention) {
  // Azimuth 0: from the object's +y side; 90: from its −x end; elevation 90: from above.
  EXPECT_TRUE(viewDirection(0, 0).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(viewDirection(0, 90).isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_TRUE(viewDirection(0, 180).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_NEAR((viewDirection(90, 37) - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(viewDirection(24, 123).norm(), 1.0, 1e-12);
}

TEST(Appearance, TheViewChosenIsTheNearestInAngle) {
  TempDir dir;
  test::writeAppearanceFixture(dir.path(), 1);
  const AppearanceLibrary library = AppearanceLibrary::load(dir.path());
  const AppearanceInstance& instance = library.instances()[0];
  // Hand-picked: just off each side view, and from high above.
  EXPECT_EQ(instance.nearestView(viewDirection(10, 20)), 0u);
  EXPECT_EQ(instance.nearestView(viewDirection(5, 80)), 1u);
  EXPECT_EQ(instance.nearestView(viewDirection(0, 200)), 2u);
  EXPECT_EQ(instance.nearestView(viewDirection(0, -80)), 3u);
  EXPECT_EQ(instance.nearestView(viewDirection(70, 45)), 4u);
  // The law, on many directions: no view is nearer than the chosen one.
  Rng rng(5);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d d(rng.normal(), rng.normal(), std::abs(rng.normal()));
    const std::size_t chosen = instance.nearestView(d);
    const auto angle = [&](std::size_t v) {
      const auto& view = instance.views[v];
      return std::acos(std::clamp(
          viewDirection(view.elevation_deg, view.azimuth_deg).dot(d.normalized()), -1.0, 1.0));
    };
    for (std::size_t v = 0; v < instance.views.size(); ++v) {
      EXPECT_LE(angle(chosen), angle(v) + 1e-12);
    }
  }
}

TEST(Appearance, BadRootsAndRowsNameTheFileAndLine) {
  TempDir dir;
  EXPECT_DATA_ERROR((void)AppearanceLibrary::load(dir / "missing"), "missing", "not a folder");
  EXPECT_DATA_ERROR((void)AppearanceLibrary::load(dir.path()), "views.csv", "missing views.csv");
  test::writeAppearanceFixture(dir.path(), 1);
  const std::string good = test::readText(dir / "views.csv");
  const auto expect = [&](const std::string& csv, const std::string& where,
                          const std::string& message) {
    test::writeText(dir / "views.csv", csv);
    EXPECT_DATA_ERROR((void)AppearanceLibrary::load(dir.path()), where, message);
  };
  // Line 2 is apple1's first view.
  expect(test::replaced(good, "apple,apple1,0,0,", "plum,apple1,0,0,"), "views.csv:2",
         "not an ETH-80 category");
  expect(test::replaced(good, "apple,apple1,0,0,", "apple,apple1,95,0,"), "views.csv:2",
         "elevation_deg");
  expect(test::replaced(good, "apple,apple1,0,0,", "apple,apple1,0,x,"), "views.csv:2",
         "azimuth_deg");
  expect(test::replaced(good, "apple,apple1,0,0,", "apple,,0,0,"), "views.csv:2",
         "instance: empty");
  expect(test::replaced(good, "apple/apple1/0-0.png", "apple/apple1/none.png"), "views.csv:2",
         "image: no such image file");
  expect(test::replaced(good, "apple/apple1/0-0.png", "../outside.png"), "views.csv:2",
         "must not leave the root");
  expect(test::replaced(good, "apple/apple1/0-0.png", "/etc/passwd"), "views.csv:2",
         "relative to the root");
  expect(test::replaced(good, "apple/apple1/0-0.png", "apple/apple1"), "views.csv:2",
         "not a regular file");
  expect(test::replaced(good, "apple,apple1,0,90,", "apple,apple1,0,0,"), "views.csv:3",
         "duplicate view");
  expect(test::replaced(good, "car,car1,0,0,", "apple,car1,0,0,"), "views.csv", "two categories");
  // A file that is not an image, and a mask of another size.
  test::writeText(dir / "apple/apple1/junk.png", "not a png");
  expect(test::replaced(good, "apple/apple1/0-0.png", "apple/apple1/junk.png"), "views.csv:2",
         "cannot decode");
  test::writeText(dir / "views.csv", good);
  {
    Image big(20, 20, 1, 1);
    io::writePng(dir / "big-mask.png", big);
    expect(test::replaced(good, "apple/apple1/0-0-mask.png", "big-mask.png"), "views.csv:2",
           "not the size of its image");
    Image empty(16, 16, 1, 0);
    io::writePng(dir / "empty-mask.png", empty);
    expect(test::replaced(good, "apple/apple1/0-0-mask.png", "empty-mask.png"), "views.csv:2",
           "no object pixel");
  }
  // Two bad rows: the earlier is reported, whichever kind of check each fails (images are
  // decoded in parallel after the rows are checked).
  expect(test::replaced(test::replaced(good, "apple/apple1/0-0.png", "apple/apple1/none.png"),
                        "apple,apple1,0,90,", "plum,apple1,0,90,"),
         "views.csv:2", "image: no such image file");
  expect(test::replaced(test::replaced(good, "apple,apple1,0,0,", "plum,apple1,0,0,"),
                        "apple/apple1/0-90.png", "apple/apple1/none.png"),
         "views.csv:2", "not an ETH-80 category");
  // A category without any instance.
  std::string no_cups;
  std::istringstream lines(good);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("cup,", 0) != 0) no_cups += line + "\n";
  }
  expect(no_cups, "views.csv", "no instance of category cup");
}

TEST(Appearance, InstanceSplitParsesAndValidates) {
  const auto split = InstanceSplit::parse("7:8");
  ASSERT_TRUE(split.has_value());
  EXPECT_EQ(split->train_instances, 7);
  EXPECT_EQ(split->train_homes, 8);
  EXPECT_TRUE(split->enabled());
  EXPECT_NO_THROW(split->validate(10));
  EXPECT_FALSE(InstanceSplit::parse("7").has_value());
  EXPECT_FALSE(InstanceSplit::parse("7:8x").has_value());
  EXPECT_FALSE(InstanceSplit::parse("a:b").has_value());
  EXPECT_THROW(InstanceSplit::parse("10:8")->validate(10), OptionError);
  EXPECT_THROW(InstanceSplit::parse("0:8")->validate(10), OptionError);
  EXPECT_THROW(InstanceSplit::parse("-1:8")->validate(10), OptionError);
  EXPECT_FALSE(InstanceSplit{}.enabled());
  EXPECT_NO_THROW(InstanceSplit{}.validate(10));
}

Scene clutteredHome(std::uint64_t seed) {
  HomeOptions o;
  o.min_rooms = o.max_rooms = 2;
  o.clutter = ClutterLevel::kCluttered;
  Rng rng(seed);
  return generateHome(o, rng);
}

TEST(Appearance, AssignsInstancesOfTheirCategorySizeHonouringTheSplit) {
  TempDir dir;
  test::writeAppearanceFixture(dir.path(), 3);
  const AppearanceLibrary library = AppearanceLibrary::load(dir.path());
  const InstanceSplit split{2, 1};  // instances 1–2 in home 1, instance 3 in the others
  for (const int home : {0, 1}) {
    Scene scene = clutteredHome(3);
    const Scene before = scene;
    Rng rng(11);
    assignInstances(scene, library, split, home, rng);
    ASSERT_EQ(scene.objects.size(), before.objects.size());
    std::set<std::size_t> categories;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const SceneObject& o = scene.objects[i];
      ASSERT_TRUE(o.appearance.has_value());
      const auto category = appearanceCategoryIndex(o.appearance->category);
      ASSERT_TRUE(category.has_value());
      categories.insert(*category);
      const AppearanceInstance* instance = library.find(o.appearance->instance);
      ASSERT_NE(instance, nullptr);
      EXPECT_EQ(instance->category, *category);
      EXPECT_EQ(instance->number <= 2, home == 0) << o.appearance->instance;
      // Size within the category's range, or shrunk (never grown) to clear a neighbour.
      const CategorySize& range = categorySize(*category);
      const double length = 2 * o.extent.half_extent.x();
      const double height = o.extent.z_max - o.extent.z_min;
      EXPECT_LE(length, range.size_max.x() + 1e-12);
      EXPECT_LE(height, range.size_max.z() + 1e-12);
      EXPECT_GT(length, 0.3 * range.size_min.x());
      EXPECT_EQ(o.extent.z_min, 0.0);
      EXPECT_EQ(o.extent.center_xy, before.objects[i].extent.center_xy);
      EXPECT_EQ(o.extent.yaw, before.objects[i].extent.yaw);
      ASSERT_EQ(o.parts.size(), 1u);
    }
    EXPECT_GE(categories.size(), 5u);  // uniform over eight, dozens of objects
    EXPECT_EQ(scene.furniture.size(), before.furniture.size());
    // Deterministic in the stream.
    Scene again = clutteredHome(3);
    Rng rng2(11);
    assignInstances(again, library, split, home, rng2);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      EXPECT_EQ(again.objects[i].appearance->instance, scene.objects[i].appearance->instance);
      EXPECT_EQ(again.objects[i].extent.half_extent, scene.objects[i].extent.half_extent);
    }
  }
}

TEST(Appearance, SharedEth80HasEightyInstancesOfFortyOneViews) {
  const auto root = test::sharedEth80();
  if (root.empty()) GTEST_SKIP() << "ETH-80 not found at ../shared/data/eth80";
  const AppearanceLibrary library = AppearanceLibrary::load(root);
  ASSERT_EQ(library.instances().size(), 80u);
  EXPECT_EQ(library.maxInstanceNumber(), 10);
  for (const AppearanceInstance& instance : library.instances()) {
    EXPECT_EQ(instance.views.size(), 41u) << instance.name;
    EXPECT_EQ(instance.views[0].image.width, 64);
  }
  // The README's car ids, in natural order.
  EXPECT_EQ(library.instances()[library.instancesOf(1)[3]].name, "car5");
  EXPECT_EQ(library.instances()[library.instancesOf(1)[9]].name, "car14");
}

}  // namespace
}  // namespace voxmatch::sim
