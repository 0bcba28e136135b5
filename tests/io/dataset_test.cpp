#include "voxmatch/io/dataset.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

TEST(Dataset, ReadsEpisodesSessionsAndObjectsWhereTheyAre) {
  TempDir dir;
  test::writeSessionFiles(dir / "data" / "a", test::validSessionFiles());
  test::writeSessionFiles(dir / "data" / "b", test::validSessionFiles());
  test::writeText(dir / "data" / "b" / "objects.csv",
                  "object_id,label,x,y,z,height\n3,sock,1.0,2.0,0.0,0.1\n4,shoe,0,0,0,0.2\n");
  const Dataset d = loadDataset(dir / "data", {}, Objects::kRead);
  ASSERT_EQ(d.episodes.size(), 2u);
  ASSERT_EQ(d.sessions.size(), 2u);
  EXPECT_EQ(d.sessions[1].folder, dir / "data" / "b");
  EXPECT_EQ(d.sessions[1].episode, d.episodes[1].id());
  ASSERT_EQ(d.objects.size(), 2u);
  EXPECT_TRUE(d.objects[0].empty());
  ASSERT_EQ(d.objects[1].size(), 2u);
  EXPECT_NEAR(d.objects[1].at(ObjectId(3)).center.z(), 0.05, 1e-12);
  EXPECT_NO_THROW(d.requireGroundTruth("evaluate"));
  // Without Objects::kRead objects.csv is not read, not even a malformed one.
  test::writeText(dir / "data" / "b" / "objects.csv", "garbage\n");
  const Dataset skipped = loadDataset(dir / "data");
  ASSERT_EQ(skipped.objects.size(), 2u);
  EXPECT_TRUE(skipped.objects[1].empty());
  EXPECT_THROW((void)loadDataset(dir / "data", {}, Objects::kRead), DataError);
}

// An objects.csv must list every object its detections show: a header alone, or one object
// left out, would make reachable pairs silently disappear from evaluation.
TEST(Dataset, ObjectsCsvMustListEveryObjectItsDetectionsShow) {
  TempDir dir;
  test::writeSessionFiles(dir / "s", test::validSessionFiles());
  test::writeText(dir / "s" / "objects.csv", "object_id,label,x,y,z,height\n");
  EXPECT_DATA_ERROR((void)loadDataset(dir / "s", {}, Objects::kRead), "s/objects.csv",
                    "object_id 3 of detection 0 is not listed");
  test::writeText(dir / "s" / "objects.csv", "object_id,label,x,y,z,height\n3,sock,1,2,0,0.1\n");
  EXPECT_DATA_ERROR((void)loadDataset(dir / "s", {}, Objects::kRead), "s/objects.csv",
                    "object_id 4 of detection 2 is not listed");
}

TEST(Dataset, ObjectsOfOneSessionAsTheDatasetReadsThem) {
  TempDir dir;
  test::writeSessionFiles(dir / "s", test::validSessionFiles());
  const Episode episode = readSession(dir / "s");
  EXPECT_TRUE(readSessionObjects(dir / "s", episode).empty());
  test::writeText(dir / "s" / "objects.csv",
                  "object_id,label,x,y,z,height\n3,sock,1,2,0,0.1\n4,shoe,0,0,0,0.2\n");
  const auto objects = readSessionObjects(dir / "s", episode);
  EXPECT_EQ(objects.size(), 2u);
  const auto loaded = loadDataset(dir / "s", {}, Objects::kRead).objects[0];
  ASSERT_EQ(loaded.size(), 2u);
  EXPECT_EQ(loaded.at(ObjectId(4)).label, objects.at(ObjectId(4)).label);
  EXPECT_EQ(loaded.at(ObjectId(3)).center, objects.at(ObjectId(3)).center);
  test::writeText(dir / "s" / "objects.csv", "object_id,label,x,y,z,height\n3,sock,1,2,0,0.1\n");
  EXPECT_DATA_ERROR((void)readSessionObjects(dir / "s", episode), "s/objects.csv",
                    "object_id 4 of detection 2 is not listed");
}

TEST(Dataset, AnEpisodeWithoutObjectIdsHasNoGroundTruth) {
  TempDir dir;
  test::SessionFiles files = test::validSessionFiles();
  files.detections_csv =
      "detection_id,frame_id,x_min,y_min,x_max,y_max,score,label\n"
      "0,0,100,200,150,260,0.9,sock\n";
  test::writeSessionFiles(dir / "s", files);
  const Dataset d = loadDataset(dir / "s");
  EXPECT_DATA_ERROR(d.requireGroundTruth("compare"), "detections.csv:1",
                    "no ground truth to compare against");
}

}  // namespace
}  // namespace voxmatch::io
