#include "voxmatch/io/objects_csv.hpp"

#include "test_util.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

TEST(ObjectsCsv, ReadsCentresAtHalfHeight) {
  TempDir dir;
  test::writeText(dir / "objects.csv",
                  "object_id,label,x,y,z,yaw,length,width,height,parts,group\n"
                  "0,shoe,1.5,2,0,0.3,0.3,0.1,0.1,1,-1\n"
                  "4,bag,-1,0.5,0,0,0.4,0.2,0.4,1,2\n");
  const auto objects = readObjectsCsv(dir / "objects.csv");
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects.at(ObjectId(0)).label, "shoe");
  EXPECT_EQ(objects.at(ObjectId(0)).center, Eigen::Vector3d(1.5, 2, 0.05));
  EXPECT_EQ(objects.at(ObjectId(4)).center, Eigen::Vector3d(-1, 0.5, 0.2));
}

TEST(ObjectsCsv, RejectsBadRows) {
  TempDir dir;
  test::writeText(dir / "o.csv", "object_id,label,x,y,z\n0,shoe,1,2,0\n");
  EXPECT_DATA_ERROR((void)readObjectsCsv(dir / "o.csv"), "o.csv:1", "missing column (height)");
  test::writeText(dir / "o.csv",
                  "object_id,label,x,y,z,height\n0,shoe,1,2,0,0.1\n0,bag,1,2,0,0.1\n");
  EXPECT_DATA_ERROR((void)readObjectsCsv(dir / "o.csv"), "o.csv:3", "duplicate object_id (0)");
  test::writeText(dir / "o.csv", "object_id,label,x,y,z,height\n-1,shoe,1,2,0,0.1\n");
  EXPECT_DATA_ERROR((void)readObjectsCsv(dir / "o.csv"), "o.csv:2", "object_id must be >= 0");
  test::writeText(dir / "o.csv", "object_id,label,x,y,z,height\n3,shoe,1,nan,0,0.1\n");
  EXPECT_DATA_ERROR((void)readObjectsCsv(dir / "o.csv"), "o.csv:2", "y: not finite");
  test::writeText(dir / "o.csv", "object_id,label,x,y,z,height\n3,shoe,1,2,0,-0.1\n");
  EXPECT_DATA_ERROR((void)readObjectsCsv(dir / "o.csv"), "o.csv:2", "height must be >= 0 (-0.1)");
}

}  // namespace
}  // namespace voxmatch::io
