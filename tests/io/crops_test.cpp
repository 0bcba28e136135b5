#include "voxmatch/io/crops.hpp"

#include "test_util.hpp"
#include "voxmatch/io/image_io.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

TEST(Crops, TheWindowIsSquareAroundTheBoxWithItsMargin) {
  const Box w = cropWindow(Box{100, 200, 140, 220}, 0.1);  // 40 × 20, centre (120, 210)
  EXPECT_DOUBLE_EQ(w.x_min, 120 - 24);
  EXPECT_DOUBLE_EQ(w.x_max, 120 + 24);
  EXPECT_DOUBLE_EQ(w.y_min, 210 - 24);
  EXPECT_DOUBLE_EQ(w.y_max, 210 + 24);
  const Box tight = cropWindow(Box{0, 0, 10, 30}, 0.0);
  EXPECT_DOUBLE_EQ(tight.x_max - tight.x_min, 30);
}

TEST(Crops, CutCopiesPadsBlackAndResamples) {
  Image frame(20, 10, 3);
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 20; ++x) {
      for (int c = 0; c < 3; ++c) frame.at(x, y, c) = static_cast<std::uint8_t>(10 * x + y + c);
    }
  }
  // A window of the crop's own size is a copy.
  const Image copy = cutCrop(frame, Box{4, 2, 12, 10}, 8);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) EXPECT_EQ(copy.at(x, y, 1), frame.at(x + 4, y + 2, 1));
  }
  // Past the border: black.
  const Image padded = cutCrop(frame, Box{16, -4, 24, 4}, 8);
  EXPECT_EQ(padded.at(7, 0, 0), 0);
  EXPECT_EQ(padded.at(0, 4, 0), frame.at(16, 0, 0));
  // Halving averages 2 × 2 blocks.
  Image checker(4, 4, 1);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) checker.at(x, y) = (x + y) % 2 == 0 ? 200 : 100;
  }
  const Image half = cutCrop(checker, Box{0, 0, 4, 4}, 2);
  EXPECT_EQ(half.at(0, 0), 150);
  EXPECT_EQ(half.at(1, 1), 150);
  EXPECT_THROW((void)cutCrop(Image(), Box{0, 0, 4, 4}, 2), std::invalid_argument);
  EXPECT_THROW((void)cutCrop(frame, Box{0, 0, NAN, 4}, 2), std::invalid_argument);
  EXPECT_THROW((void)cutCrop(frame, Box{0, 0, 4, 4}, 0), std::invalid_argument);
}

TEST(Crops, OptionsAreValidated) {
  EXPECT_NO_THROW((CropOptions{64, 0.1}.validate()));
  EXPECT_THROW((CropOptions{4, 0.1}.validate()), OptionError);
  EXPECT_THROW((CropOptions{2000, 0.1}.validate()), OptionError);
  EXPECT_THROW((CropOptions{64, -0.1}.validate()), OptionError);
  EXPECT_THROW((CropOptions{64, NAN}.validate()), OptionError);
}

// A session of test::validSessionFiles whose frames name images of the camera's size.
void writeSessionWithImages(const std::filesystem::path& folder) {
  test::SessionFiles files = test::validSessionFiles();
  std::string frames = "frame_id,timestamp,image\n";
  for (int f = 0; f < 5; ++f) {
    frames += std::to_string(f) + "," + std::to_string(0.25 * f) + ",images/" + std::to_string(f) +
              ".png\n";
  }
  files.frames_csv = frames;
  test::writeSessionFiles(folder, files);
  std::filesystem::create_directories(folder / "images");
  for (int f = 0; f < 5; ++f) {
    Image image(640, 480, 3, static_cast<std::uint8_t>(40 * f + 10));
    writePng(folder / "images" / (std::to_string(f) + ".png"), image);
  }
}

TEST(Crops, DatasetCropsAreWrittenAndIndexed) {
  TempDir dir;
  writeSessionWithImages(dir / "data" / "s1");
  const Dataset dataset = loadDataset(dir / "data");
  std::filesystem::create_directories(dir / "out");
  const CropRun run = writeDatasetCrops(dataset, dir / "out", {16, 0.1}, 2);
  const auto& detections = dataset.episodes[0].detections();
  EXPECT_EQ(run.crops, detections.size());
  std::vector<std::filesystem::path> folders = {dir / "out" / "s1"};
  const CropIndex index = CropIndex::scan(dataset.episodes, folders);
  EXPECT_EQ(index.size(), detections.size());
  for (const Detection& d : detections) {
    const auto path = index.path(0, d.id);
    ASSERT_TRUE(path.has_value());
    EXPECT_EQ(*path, cropPath(dataset.episodes[0], d.id));
    const Image crop = readImage(dir / "out" / *path, 3);
    EXPECT_EQ(crop.width, 16);
    // Uniform frames: the crop has the frame's value (or black padding).
    const int value = 40 * static_cast<int>(d.frame_id.value()) + 10;
    EXPECT_TRUE(crop.at(8, 8, 0) == value || crop.at(8, 8, 0) == 0);
  }
  // No crops folder, or one without this episode's files: none.
  const std::vector<std::filesystem::path> empty = {dir / "nowhere"};
  EXPECT_EQ(CropIndex::scan(dataset.episodes, empty).size(), 0u);
  EXPECT_FALSE(CropIndex{}.path(0, DetectionId(0)).has_value());
  EXPECT_THROW((void)CropIndex::scan(dataset.episodes, {}), std::invalid_argument);
}

TEST(Crops, MissingOrBadImagesNameTheFrameRow) {
  TempDir dir;
  writeSessionWithImages(dir / "s1");
  const Dataset dataset = loadDataset(dir / "s1");
  const std::string frames = test::readText(dir / "s1" / "frames.csv");
  const auto expect = [&](const std::string& where, const std::string& message) {
    std::filesystem::remove_all(dir / "out");
    std::filesystem::create_directories(dir / "out");
    EXPECT_DATA_ERROR(writeDatasetCrops(loadDataset(dir / "s1"), dir / "out", {16, 0.1}, 1), where,
                      message);
  };
  const int frame = static_cast<int>(dataset.episodes[0].detections()[0].frame_id.value());
  const std::string image = "images/" + std::to_string(frame) + ".png";
  const std::string line = "frames.csv:" + std::to_string(frame + 2);
  std::filesystem::rename(dir / "s1" / image, dir / "s1" / "moved.png");
  expect(line, "no such file");
  std::filesystem::create_directories(dir / "s1" / image);
  expect(line, "not a regular file");
  std::filesystem::remove_all(dir / "s1" / image);
  test::writeText(dir / "s1" / image, "junk");
  expect(line, "cannot decode");
  writePng(dir / "s1" / image, Image(320, 240, 3));
  expect(line, "camera.yaml says 640x480");
  test::writeText(dir / "s1" / "frames.csv", test::replaced(frames, "," + image, ","));
  expect(line, "names no image");
}

}  // namespace
}  // namespace voxmatch::io
