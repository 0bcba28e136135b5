#include "voxmatch/ssl/data.hpp"

#include <set>

#include "test_util.hpp"
#include "voxmatch/sim/simulator.hpp"

namespace voxmatch::ssl {
namespace {

using test::TempDir;

// Three tiny homes with ETH-80-like appearance and 16 px crops.
std::filesystem::path pixelDataset(const TempDir& dir) {
  test::writeAppearanceFixture(dir / "eth", 2);
  sim::SimulatorOptions o = sim::SimulatorOptions::preset(sim::Preset::kTiny);
  o.homes = 3;
  o.home.clutter = sim::ClutterLevel::kCluttered;
  o.appearance.root = dir / "eth";
  o.appearance.crop = {16, 0.1};
  (void)sim::simulateDataset(o, dir / "data", false, false, 1);
  return dir / "data";
}

TEST(CropSet, EveryCropWithItsClassAndSplit) {
  TempDir dir;
  const auto data = pixelDataset(dir);
  const io::Dataset dataset = io::loadDataset(data, {}, io::Objects::kRead);
  const CropSet set = loadCropSet(dataset, data, 8, {0.34});
  std::size_t detections = 0;
  for (const Episode& e : dataset.episodes) detections += e.detections().size();
  ASSERT_EQ(set.items.size(), detections);
  EXPECT_EQ(set.images.sizes(),
            (std::vector<std::int64_t>{static_cast<std::int64_t>(detections), 3, 8, 8}));
  EXPECT_EQ(set.test_sessions, 2u);  // ⌈0.34 × 3⌉: home_0002 and home_0003
  for (const CropItem& item : set.items) {
    EXPECT_EQ(item.train, set.episodes[item.episode] == "home_0001");
    ASSERT_TRUE(item.object.has_value());
    if (*item.object == kFalsePositiveObject) {
      EXPECT_EQ(item.label, -1);
    } else {
      ASSERT_GE(item.label, 0);
      // The true class: objects.csv's category of the object.
      const auto& truth = dataset.objects[item.episode].at(*item.object);
      EXPECT_EQ(set.classes[static_cast<std::size_t>(item.label)], truth.label);
    }
  }
  EXPECT_TRUE(std::is_sorted(set.classes.begin(), set.classes.end()));
  EXPECT_EQ(set.indices(true).size() + set.indices(false).size(), set.items.size());
  const torch::Tensor f = toFloat(set.images);
  EXPECT_LE(f.max().item<double>(), 1.0);
}

TEST(CropSet, BadInputs) {
  TempDir dir;
  const auto data = pixelDataset(dir);
  const io::Dataset dataset = io::loadDataset(data, {}, io::Objects::kRead);
  EXPECT_THROW((void)loadCropSet(dataset, data, 4, {}), OptionError);
  EXPECT_THROW((void)loadCropSet(dataset, data, 16, {1.0}), OptionError);
  EXPECT_DATA_ERROR((void)loadCropSet(dataset, dir / "nowhere", 16, {}), "nowhere",
                    "no crops found");
  const io::Dataset one = io::loadDataset(data / "home_0001", {}, io::Objects::kRead);
  EXPECT_DATA_ERROR((void)loadCropSet(one, data, 16, {}), "data", "at least two sessions");
}

TEST(Positives, TruthListsOnlyOtherViewsOfTheSameObject) {
  TempDir dir;
  const auto data = pixelDataset(dir);
  const io::Dataset dataset = io::loadDataset(data, {}, io::Objects::kRead);
  const CropSet set = loadCropSet(dataset, data, 8, {});
  const PositiveLists lists = truthPositives(set);
  std::size_t total = 0;
  for (std::size_t i = 0; i < lists.size(); ++i) {
    for (const std::int64_t j : lists[i]) {
      const CropItem& a = set.items[i];
      const CropItem& b = set.items[static_cast<std::size_t>(j)];
      EXPECT_NE(static_cast<std::int64_t>(i), j);
      EXPECT_EQ(a.episode, b.episode);
      EXPECT_EQ(*a.object, *b.object);
      EXPECT_NE(*a.object, kFalsePositiveObject);
      ++total;
    }
  }
  EXPECT_GT(total, 0u);
}

TEST(Positives, ReadFromAMiningRunAndCheckedAgainstTheDataset) {
  TempDir dir;
  const auto data = pixelDataset(dir);
  const io::Dataset dataset = io::loadDataset(data, {}, io::Objects::kRead);
  const CropSet set = loadCropSet(dataset, data, 8, {});
  const auto& d = dataset.episodes[0].detections();
  ASSERT_GE(d.size(), 3u);
  const auto row = [&](std::int64_t a, std::vector<std::int64_t> positives) {
    std::string line =
        "{\"episode\":\"home_0001\",\"detection\":" + std::to_string(a) + ",\"positives\":[";
    for (std::size_t k = 0; k < positives.size(); ++k) {
      if (k > 0) line += ',';
      line += "{\"detection\":";
      line += std::to_string(positives[k]);
      line += '}';
    }
    return line + "]}\n";
  };
  const std::int64_t a = d[0].id.value(), b = d[1].id.value(), c = d[2].id.value();
  test::writeText(dir / "p.jsonl", row(a, {b, c}) + row(b, {a}));
  const PositiveLists lists = readPositives(dir / "p.jsonl", dataset, set);
  std::int64_t ia = -1, ib = -1;
  for (std::size_t i = 0; i < set.items.size(); ++i) {
    if (set.items[i].episode == 0 && set.items[i].detection.value() == a)
      ia = static_cast<std::int64_t>(i);
    if (set.items[i].episode == 0 && set.items[i].detection.value() == b)
      ib = static_cast<std::int64_t>(i);
  }
  EXPECT_EQ(lists[static_cast<std::size_t>(ia)].size(), 2u);
  EXPECT_EQ(lists[static_cast<std::size_t>(ib)], (std::vector<std::int64_t>{ia}));
  test::writeText(dir / "p.jsonl", row(a, {b}) + row(a, {999999}));
  EXPECT_DATA_ERROR((void)readPositives(dir / "p.jsonl", dataset, set), "p.jsonl:2",
                    "unknown detection of home_0001");
  test::writeText(dir / "p.jsonl", "{\"episode\":\"home_9\",\"detection\":0,\"positives\":[]}\n");
  EXPECT_DATA_ERROR((void)readPositives(dir / "p.jsonl", dataset, set), "p.jsonl:1",
                    "unknown episode");
  test::writeText(dir / "p.jsonl", row(a, {b}) + "{not json\n");
  EXPECT_DATA_ERROR((void)readPositives(dir / "p.jsonl", dataset, set), "p.jsonl:2",
                    "malformed JSON");
  test::writeText(dir / "p.jsonl", "{\"episode\":\"home_0001\"}\n");
  EXPECT_DATA_ERROR((void)readPositives(dir / "p.jsonl", dataset, set), "p.jsonl:1",
                    "expected episode, detection and positives");
}

}  // namespace
}  // namespace voxmatch::ssl
