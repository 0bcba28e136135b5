#include "voxmatch/io/csv.hpp"

#include "test_util.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

TEST(Csv, ReadsHeaderAndRowsWithLineNumbers) {
  TempDir dir;
  test::writeText(dir / "t.csv", "a, b ,c\r\n1,2,3\n\n4,\"x, \"\"y\"\"\",6\n");
  const CsvTable t = CsvTable::read(dir / "t.csv");
  EXPECT_EQ(t.header(), (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.rows()[1].line, 4u);
  EXPECT_EQ(t.rows()[1].fields[1], "x, \"y\"");
  EXPECT_EQ(t.column("b"), 1u);
  EXPECT_FALSE(t.findColumn("z"));
  EXPECT_DATA_ERROR((void)t.column("z"), "t.csv:1", "missing column (z)");
}

TEST(Csv, ARowMayStartWithAHash) {
  // '#' starts a comment in trajectories, not in CSV: such a row is data.
  TempDir dir;
  test::writeText(dir / "t.csv", "label,n\n#1,2\n  \n# x,3");
  const CsvTable t = CsvTable::read(dir / "t.csv");
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.rows()[0].fields[0], "#1");
  EXPECT_EQ(t.rows()[1].line, 4u);
  EXPECT_EQ(t.rows()[1].fields[0], "# x");
}

TEST(Csv, IgnoresAUtf8ByteOrderMark) {
  TempDir dir;
  test::writeText(dir / "bom.csv",
                  "\xEF\xBB\xBF"
                  "frame_id,timestamp\n0,0\n");
  EXPECT_EQ(CsvTable::read(dir / "bom.csv").column("frame_id"), 0u);
}

TEST(Csv, RejectsMalformedTables) {
  TempDir dir;
  test::writeText(dir / "count.csv", "a,b\n1,2\n1,2,3\n");
  EXPECT_DATA_ERROR((void)CsvTable::read(dir / "count.csv"), "count.csv:3",
                    "expected 2 fields, found 3");
  test::writeText(dir / "dup.csv", "a,a\n");
  EXPECT_DATA_ERROR((void)CsvTable::read(dir / "dup.csv"), "dup.csv:1", "duplicate column (a)");
  test::writeText(dir / "quote.csv", "a\n\"open\n");
  EXPECT_DATA_ERROR((void)CsvTable::read(dir / "quote.csv"), "quote.csv:2", "unterminated quote");
  test::writeText(dir / "empty.csv", "\n\n");
  EXPECT_DATA_ERROR((void)CsvTable::read(dir / "empty.csv"), "empty.csv", "no header row");
  EXPECT_DATA_ERROR((void)CsvTable::read(dir / "none.csv"), "none.csv", "file not found");
}

TEST(Csv, SplitsQuotesAnywhereInAField) {
  using V = std::vector<std::string>;
  EXPECT_EQ(*splitCsvLine("a\"b,c\"d,e"), (V{"ab,cd", "e"}));  // quotes open and close mid-field
  EXPECT_EQ(*splitCsvLine("\"x\"\"y\",\"\",,z"), (V{"x\"y", "", "", "z"}));
  EXPECT_EQ(*splitCsvLine(",,"), (V{"", "", ""}));
  EXPECT_EQ(*splitCsvLine(" a , b "), (V{" a ", " b "}));
  EXPECT_FALSE(splitCsvLine("a,\"b"));
  EXPECT_FALSE(splitCsvLine("\"\"\""));
}

TEST(Csv, FieldsRoundTripThroughQuoting) {
  for (const std::string s : {"plain", "a,b", "say \"hi\"", " padded ", ""}) {
    const auto fields = splitCsvLine(csvField(s) + "," + csvField("next"));
    ASSERT_TRUE(fields);
    ASSERT_EQ(fields->size(), 2u);
    EXPECT_EQ((*fields)[0], s);
  }
  EXPECT_EQ(csvField("plain"), "plain");
}

}  // namespace
}  // namespace voxmatch::io
