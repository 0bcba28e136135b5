#include "voxmatch/io/text.hpp"

#include <cmath>

#include "test_util.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

TEST(Text, ParsesNumbersStrictly) {
  EXPECT_DOUBLE_EQ(parseDouble(" 1.5e-3 ", "f", 1, "x"), 1.5e-3);
  EXPECT_DOUBLE_EQ(parseDouble("+2", "f", 1, "x"), 2.0);
  EXPECT_EQ(parseInt("-42", "f", 1, "id"), -42);
  EXPECT_DATA_ERROR((void)parseDouble("1.2.3", "f.csv", 4, "x_min"), "f.csv:4",
                    "x_min: malformed number (1.2.3)");
  EXPECT_DATA_ERROR((void)parseDouble("", "f.csv", 4, "x"), "f.csv:4", "malformed number");
  EXPECT_DATA_ERROR((void)parseDouble("nan", "f.csv", 5, "score"), "f.csv:5",
                    "score: not finite (nan)");
  EXPECT_DATA_ERROR((void)parseDouble("-inf", "f.csv", 5, "y"), "f.csv:5", "not finite");
  EXPECT_DATA_ERROR((void)parseInt("3.0", "f.csv", 6, "frame_id"), "f.csv:6",
                    "frame_id: malformed integer (3.0)");
  EXPECT_DATA_ERROR((void)parseInt("99999999999999999999", "f", 1, "id"), "f:1",
                    "malformed integer");
}

TEST(Text, FormattedDoublesReadBackExactly) {
  for (const double v : {0.1, 1.0 / 3.0, -1e-300, 123456789.125, 0.0}) {
    EXPECT_EQ(parseDouble(formatDouble(v), "f", 1, "v"), v);
  }
  EXPECT_EQ(formatDouble(0.5), "0.5");
}

TEST(Text, ReadsLinesSkippingBlanksAndComments) {
  TempDir dir;
  test::writeText(dir / "a.txt", "# header\r\n1 2\r\n\n   \n  # indented comment\n3\t4\n");
  const auto lines = readTextLines(dir / "a.txt");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].number, 2u);
  EXPECT_EQ(lines[0].text, "1 2");
  EXPECT_EQ(lines[1].number, 6u);
  EXPECT_DATA_ERROR((void)readTextLines(dir / "missing.txt"), "missing.txt", "file not found");
  EXPECT_DATA_ERROR((void)readTextLines(dir.path()), dir.path().string(), "is a folder");
}

TEST(Text, SplitsOnWhitespaceRuns) {
  const auto t = splitWhitespace("  a\t b   c ");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], "a");
  EXPECT_EQ(t[2], "c");
  EXPECT_TRUE(splitWhitespace("   ").empty());
}

TEST(Text, SplitsCommaListsKeepingEmptyItems) {
  using V = std::vector<std::string_view>;
  EXPECT_EQ(splitCommas("a,b,c"), (V{"a", "b", "c"}));
  EXPECT_EQ(splitCommas("a"), (V{"a"}));
  EXPECT_EQ(splitCommas(""), (V{""}));
  EXPECT_EQ(splitCommas("a,"), (V{"a", ""}));
  EXPECT_EQ(splitCommas(",a,,b"), (V{"", "a", "", "b"}));
}

}  // namespace
TEST(Text, FlowNestingCountsBracketsOutsideQuotesAndComments) {
  EXPECT_EQ(flowNesting("a: [1, {b: [2]}]\n", 64).deepest, 3);
  EXPECT_EQ(flowNesting("a: '[[[' # [[[[\nb: \"{{\\\"{\"\n", 64).deepest, 0);
  const FlowNesting deep = flowNesting("a: 1\nb: [[\n  [[\n", 3);
  EXPECT_EQ(deep.deepest, 4);
  EXPECT_EQ(deep.line_past_limit, 3u);  // the fourth [ opens on line 3
  EXPECT_EQ(flowNesting(std::string(100000, '['), 64).line_past_limit, 1u);
  EXPECT_EQ(flowNesting("[[]]", 2).line_past_limit, 0u);
}

}  // namespace voxmatch::io
