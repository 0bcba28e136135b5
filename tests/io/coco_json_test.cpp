#include "voxmatch/io/coco_json.hpp"

#include "test_util.hpp"
#include "voxmatch/io/session.hpp"

namespace voxmatch::io {
namespace {

using test::replaced;

using test::TempDir;

std::vector<Frame> frames() {
  std::vector<Frame> f(2);
  f[0].id = FrameId(0);
  f[0].image = "images/a.png";
  f[1].id = FrameId(1);
  f[1].timestamp_s = 0.1;
  f[1].image = "images/b.png";
  return f;
}

const char* kGood = R"({
  "images": [{"id": 10, "frame_id": 0}, {"id": 11, "file_name": "images/b.png"}],
  "categories": [{"id": 1, "name": "sock"}, {"id": 2, "name": "shoe"}],
  "annotations": [
    {"image_id": 10, "category_id": 1, "bbox": [100, 50, 20, 30], "score": 0.9},
    {"image_id": 11, "category_id": 2, "bbox": [5.5, 6, 10, 4], "score": 0.4, "id": 77}
  ]
})";

TEST(CocoJson, ReadsResultsAndMapsImagesToFrames) {
  TempDir dir;
  test::writeText(dir / "detections.json", kGood);
  const auto records = readCocoDetections(dir / "detections.json", frames());
  ASSERT_EQ(records.size(), 2u);
  const Detection& a = records[0].detection;
  EXPECT_EQ(a.id, DetectionId(0));
  EXPECT_EQ(a.frame_id, FrameId(0));
  EXPECT_EQ(a.label, "sock");
  EXPECT_EQ(a.box_px, (Box{100, 50, 120, 80}));  // [x, y, w, h] → corners
  EXPECT_FALSE(a.object_id);
  const Detection& b = records[1].detection;
  EXPECT_EQ(b.id, DetectionId(77));
  EXPECT_EQ(b.frame_id, FrameId(1));  // by file_name
  EXPECT_EQ(b.label, "shoe");
  EXPECT_EQ(records[1].location, "annotations[1]");
}

TEST(CocoJson, ResultsKeyAndCategoryIdsWithoutNames) {
  TempDir dir;
  test::writeText(dir / "d.json", R"({"images": [{"id": 1, "frame_id": 1}],
    "results": [{"image_id": 1, "category_id": 4, "bbox": [1, 2, 3, 4], "score": 1, "object_id": 9}]})");
  const auto records = readCocoDetections(dir / "d.json", frames());
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].detection.label, "4");
  EXPECT_EQ(records[0].detection.object_id, ObjectId(9));
}

TEST(CocoJson, BareResultsListUsesImageIdAsFrameId) {
  TempDir dir;
  test::writeText(dir / "d.json",
                  R"([{"image_id": 1, "category_id": 2, "bbox": [1, 2, 3, 4], "score": 0.5}])");
  const auto records = readCocoDetections(dir / "d.json", frames());
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].detection.frame_id, FrameId(1));
  EXPECT_EQ(records[0].location, "results[0]");
  test::writeText(dir / "d.json",
                  R"([{"image_id": 5, "category_id": 2, "bbox": [1, 2, 3, 4], "score": 0.5}])");
  EXPECT_DATA_ERROR((void)readCocoDetections(dir / "d.json", frames()), "d.json",
                    "results[0].image_id: unknown image id (5)");
}

TEST(CocoJson, RejectsBadInput) {
  TempDir dir;
  const auto expect = [&](const std::string& text, const std::string& where,
                          const std::string& what) {
    test::writeText(dir / "detections.json", text);
    EXPECT_DATA_ERROR((void)readCocoDetections(dir / "detections.json", frames()),
                      "detections.json" + where, what);
  };
  expect("{\n  \"images\": [\n  ,]\n}", ":3", "malformed JSON");
  expect("42", ": ", "expected a JSON object");
  expect(replaced(kGood, "\"image_id\": 11", "\"image_id\": 12"), ": ",
         "annotations[1].image_id: unknown image id (12)");
  expect(replaced(kGood, "[5.5, 6, 10, 4]", "[5.5, 6, -10, 4]"), ": ",
         "annotations[1].bbox: width and height must be positive ([5.5,6,-10,4])");
  expect(replaced(kGood, "[5.5, 6, 10, 4]", "[5.5, 6, 10]"), ": ",
         "annotations[1].bbox: expected [x, y, width, height]");
  expect(replaced(kGood, "\"category_id\": 2", "\"category_id\": 3"), ": ",
         "annotations[1].category_id: unknown category id (3)");
  expect(replaced(kGood, "\"score\": 0.4", "\"score\": \"high\""), ": ",
         "annotations[1].score: expected a number");
  expect(replaced(kGood, "images/b.png", "images/c.png"), ": ",
         "images[1]: file_name matches no frame's image (images/c.png)");
  expect(replaced(kGood, "\"id\": 11", "\"id\": 10"), ": ", "images[1]: duplicate image id (10)");
  expect(R"({"annotations": []})", ": ", "missing field images");
  // A number beyond a double's range is an error at its line, not an internal error.
  expect(replaced(kGood, "\"score\": 0.4", "\"score\": 1e309"), ":6",
         "number out of range (beyond ±1.8e308) (1e309)");
  // Integers past 2^63 - 1 are refused, not wrapped to negative ids.
  expect(replaced(kGood, "\"id\": 77", "\"id\": 18446744073709551615"), ": ",
         "integer out of range (at most 9223372036854775807) (18446744073709551615)");
  expect(replaced(kGood, "\"image_id\": 10", "\"image_id\": 9223372036854775808"), ": ",
         "integer out of range");
}

TEST(CocoJson, ASessionCanCarryDetectionsAsJson) {
  TempDir dir;
  test::SessionFiles files = test::validSessionFiles();
  test::writeSessionFiles(dir / "ep", files);
  std::filesystem::remove(dir / "ep" / "detections.csv");
  test::writeText(dir / "ep" / "detections.json", R"({
    "images": [{"id": 1, "file_name": "images/000002.png"}],
    "annotations": [{"image_id": 1, "category_id": 0, "bbox": [10, 10, 5, 5], "score": 0.5},
                    {"image_id": 1, "category_id": 0, "bbox": [900, 10, 5, 5], "score": 0.5}]})");
  EXPECT_DATA_ERROR((void)readSession(dir / "ep"), "detections.json: annotations[1]",
                    "box far outside");
  test::writeText(dir / "ep" / "detections.json", R"({
    "images": [{"id": 1, "file_name": "images/000002.png"}],
    "annotations": [{"image_id": 1, "category_id": 0, "bbox": [10, 10, 5, 5], "score": 0.5}]})");
  const Episode e = readSession(dir / "ep");
  ASSERT_EQ(e.detections().size(), 1u);
  EXPECT_EQ(e.detections()[0].frame_id, FrameId(2));
}

}  // namespace
}  // namespace voxmatch::io
