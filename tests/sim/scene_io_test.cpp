#include "voxmatch/sim/scene_io.hpp"

#include "test_util.hpp"
#include "voxmatch/io/csv.hpp"
#include "voxmatch/sim/home.hpp"

namespace voxmatch::sim {
namespace {

using test::TempDir;

Scene home(std::uint64_t seed) {
  HomeOptions o;
  o.min_rooms = 2;
  o.max_rooms = 3;
  o.clutter = ClutterLevel::kCluttered;
  Rng rng(seed);
  return generateHome(o, rng);
}

TEST(SceneJson, WriteThenReadIsTheSameScene) {
  TempDir dir;
  const Scene scene = home(4);
  const std::string text = formatSceneJson(scene);
  test::writeText(dir / "scene.json", text);
  const Scene back = readSceneJson(dir / "scene.json");
  EXPECT_EQ(formatSceneJson(back), text);
  ASSERT_EQ(back.objects.size(), scene.objects.size());
  EXPECT_EQ(back.objects.back().parts.size(), scene.objects.back().parts.size());
  EXPECT_EQ(back.objects.front().extent.center_xy, scene.objects.front().extent.center_xy);
  EXPECT_EQ(back.walls.size(), scene.walls.size());
  EXPECT_EQ(back.furniture.size(), scene.furniture.size());
}

TEST(SceneJson, RejectsBadFiles) {
  TempDir dir;
  test::writeText(dir / "scene.json", "{\"bounds\": 3}");
  EXPECT_DATA_ERROR((void)readSceneJson(dir / "scene.json"), "scene.json", "missing field");
  test::writeText(dir / "scene.json", "{");
  EXPECT_DATA_ERROR((void)readSceneJson(dir / "scene.json"), "scene.json", "malformed JSON");
  std::string text = formatSceneJson(home(1));
  const auto at = text.find("\"label\": \"");
  ASSERT_NE(at, std::string::npos);
  text[at + 10] = 'Q';  // the first letter of a class name
  test::writeText(dir / "scene.json", text);
  EXPECT_DATA_ERROR((void)readSceneJson(dir / "scene.json"), "scene.json", "unknown class");
}

TEST(ObjectsCsv, OneRowPerObjectWithItsPoseAndSize) {
  TempDir dir;
  const Scene scene = home(2);
  test::writeText(dir / "objects.csv", formatObjectsCsv(scene));
  const io::CsvTable t = io::CsvTable::read(dir / "objects.csv");
  EXPECT_EQ(t.header(), (std::vector<std::string>{"object_id", "label", "x", "y", "z", "yaw",
                                                  "length", "width", "height", "parts", "group"}));
  ASSERT_EQ(t.rows().size(), scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const auto& row = t.rows()[i].fields;
    EXPECT_EQ(row[0], std::to_string(o.id.value()));
    EXPECT_EQ(row[1], toString(o.object_class));
    EXPECT_EQ(std::stod(row[2]), o.extent.center_xy.x());
    EXPECT_EQ(std::stoul(row[9]), o.parts.size());
    const double length = std::stod(row[6]);
    if (o.object_class == ObjectClass::kCable) {
      EXPECT_GE(length, classSpec(o.object_class).size_min.x() - 1e-9);
      EXPECT_LE(length, classSpec(o.object_class).size_max.x() + 1e-9);
    } else {
      EXPECT_DOUBLE_EQ(length, 2 * o.extent.half_extent.x());
    }
  }
}

}  // namespace
}  // namespace voxmatch::sim
