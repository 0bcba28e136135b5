#include "voxmatch/io/text.hpp"

#include <sys/stat.h>

#include <array>
#include <cmath>
#include <stdexcept>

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
  for (const char* yaml : {".nan", ".NaN", "-.Inf", "+.INF", ".inf"}) {
    EXPECT_DATA_ERROR((void)parseDouble(yaml, "f.csv", 5, "y"), "f.csv:5", "not finite");
  }
  EXPECT_DATA_ERROR((void)parseDouble(".nan1", "f.csv", 5, "y"), "f.csv:5", "malformed number");
  EXPECT_DATA_ERROR((void)parseInt("3.0", "f.csv", 6, "frame_id"), "f.csv:6",
                    "frame_id: malformed integer (3.0)");
  EXPECT_DATA_ERROR((void)parseInt("99999999999999999999", "f", 1, "id"), "f:1",
                    "malformed integer");
}

TEST(Text, ASignIsGivenOnce) {
  EXPECT_DATA_ERROR((void)parseDouble("+-3.0", "t.txt", 2, "x"), "t.txt:2",
                    "x: malformed number (+-3.0)");
  EXPECT_DATA_ERROR((void)parseDouble("-+3.0", "t.txt", 2, "x"), "t.txt:2", "malformed number");
  EXPECT_DATA_ERROR((void)parseInt("+-3", "t.txt", 2, "id"), "t.txt:2", "malformed integer");
  EXPECT_DATA_ERROR((void)parseDouble("++3", "t.txt", 2, "x"), "t.txt:2", "malformed number");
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

TEST(Text, RecognisesWellFormedUtf8Only) {
  EXPECT_EQ(invalidUtf8("plain ascii"), std::nullopt);
  EXPECT_EQ(invalidUtf8("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\xA7\xA6"), std::nullopt);  // é € 🧦
  EXPECT_EQ(invalidUtf8("caf\xE9"), 3u);                                              // Latin-1 é
  EXPECT_EQ(invalidUtf8("a\xC0\xAF"), 1u);         // overlong '/'
  EXPECT_EQ(invalidUtf8("a\xED\xA0\x80"), 1u);     // a UTF-16 surrogate
  EXPECT_EQ(invalidUtf8("\xF4\x90\x80\x80"), 0u);  // past U+10FFFF
  EXPECT_EQ(invalidUtf8("ab\xE2\x82"), 2u);        // cut short
  EXPECT_EQ(invalidUtf8("\x80"), 0u);              // a lone continuation byte
  // Past a run of ASCII words (read eight bytes at a time), at any alignment.
  for (std::size_t pad = 0; pad < 20; ++pad) {
    EXPECT_EQ(invalidUtf8(std::string(pad, 'x') + "caf\xE9 ok"), pad + 3) << pad;
    EXPECT_EQ(invalidUtf8(std::string(pad, 'x') + "\xC3\xA9" + std::string(9, 'y')), std::nullopt);
  }
}

TEST(Text, RefusesFilesThatAreNotRegularOrTooLarge) {
  TempDir dir;
  EXPECT_DATA_ERROR((void)readTextLines(dir / "none.txt"), "none.txt", "file not found");
  EXPECT_DATA_ERROR((void)readTextLines(dir.path()), "", "is a folder, not a file");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_DATA_ERROR((void)readTextLines(dir / "fifo"), "fifo", "not a regular file");
  EXPECT_DATA_ERROR((void)readFile(dir / "fifo"), "fifo", "not a regular file");
  std::filesystem::create_symlink("/dev/zero", dir / "zero");
  EXPECT_DATA_ERROR((void)readFile(dir / "zero"), "zero", "not a regular file");
  std::filesystem::create_symlink("loop", dir / "loop");
  EXPECT_DATA_ERROR((void)readFile(dir / "loop"), "loop", "symbolic links");
  test::writeText(dir / "big.txt", std::string(100, 'x'));
  EXPECT_EQ(requireReadableFile(dir / "big.txt", 100), 100u);
  EXPECT_DATA_ERROR((void)requireReadableFile(dir / "big.txt", 99), "big.txt",
                    "file too large (at most 99 bytes are read) (100 bytes)");
}

TEST(Text, LinesMustBeUtf8AndEndInANewline) {
  TempDir dir;
  test::writeText(dir / "latin1.txt", "1 2\n# ok\nch\xE8vre\n");
  EXPECT_DATA_ERROR((void)readTextLines(dir / "latin1.txt"), "latin1.txt:3",
                    "invalid UTF-8 (byte 3 of the line)");
  test::writeText(dir / "cr.txt", "0 0 0\r1 1 1\r");
  EXPECT_DATA_ERROR((void)readTextLines(dir / "cr.txt"), "cr.txt:1",
                    "carriage return inside a line");
  test::writeText(dir / "crlf.txt", "0 0 0\r\n1 1 1\r\n");
  EXPECT_EQ(readTextLines(dir / "crlf.txt").size(), 2u);
  test::writeText(dir / "whole.yaml", "a: 1\nb: \xFF\n");
  EXPECT_DATA_ERROR((void)readFile(dir / "whole.yaml"), "whole.yaml:2", "invalid UTF-8");
}

TEST(Text, SplitsOnWhitespaceRuns) {
  const auto t = splitWhitespace("  a\t b   c ");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0], "a");
  EXPECT_EQ(t[2], "c");
  EXPECT_TRUE(splitWhitespace("   ").empty());
}

TEST(Text, SplitsIntoAFixedArrayCountingEveryToken) {
  std::array<std::string_view, 2> t;
  EXPECT_EQ(splitWhitespace("  a\t b   c ", t), 3u);  // counts all, keeps the first two
  EXPECT_EQ(t[0], "a");
  EXPECT_EQ(t[1], "b");
  EXPECT_EQ(splitWhitespace("x y", t), 2u);
  EXPECT_EQ(t[1], "y");
  EXPECT_EQ(splitWhitespace(" \t ", t), 0u);
  for (const std::string_view text : {"", "one", " 1 2\t3 4 5 ", "a\rb"}) {
    std::array<std::string_view, 8> fixed;
    const std::size_t n = splitWhitespace(text, fixed);
    const auto all = splitWhitespace(text);
    ASSERT_EQ(n, all.size()) << text;
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(fixed[i], all[i]);
  }
}

TEST(Text, EachLineIsReadTextLinesLine) {
  TempDir dir;
  test::writeText(dir / "a.txt", "# header\r\n1 2\r\n\n   \n  # indented\n3\t4\nlast");
  std::vector<TextLine> seen;
  forEachTextLine(dir / "a.txt", [&](std::size_t number, std::string_view text) {
    seen.push_back({number, std::string(text)});
  });
  const auto lines = readTextLines(dir / "a.txt");
  ASSERT_EQ(seen.size(), 3u);  // the last line needs no newline
  ASSERT_EQ(lines.size(), seen.size());
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].number, lines[i].number);
    EXPECT_EQ(seen[i].text, lines[i].text);
  }
  EXPECT_EQ(seen[2].number, 7u);
  EXPECT_EQ(seen[2].text, "last");
  // An exception from the callback stops the reading.
  int calls = 0;
  EXPECT_THROW(forEachTextLine(dir / "a.txt",
                               [&](std::size_t, std::string_view) {
                                 ++calls;
                                 throw std::runtime_error("stop");
                               }),
               std::runtime_error);
  EXPECT_EQ(calls, 1);
  EXPECT_DATA_ERROR(forEachTextLine(dir / "missing.txt", [](std::size_t, std::string_view) {}),
                    "missing.txt", "file not found");
}

TEST(Text, EveryLineBlankAndCommentOnesIncluded) {
  TempDir dir;
  test::writeText(dir / "a.txt", "# header\r\n1 2\r\n\n   \n3\nlast");
  std::vector<TextLine> seen;
  forEachLine(dir / "a.txt", [&](std::size_t number, std::string_view text) {
    seen.push_back({number, std::string(text)});
  });
  ASSERT_EQ(seen.size(), 6u);
  const std::vector<std::string> texts = {"# header", "1 2", "", "   ", "3", "last"};
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].number, i + 1);
    EXPECT_EQ(seen[i].text, texts[i]);  // '\r' removed
  }
  test::writeText(dir / "b.txt", "x\n");
  std::size_t count = 0;
  forEachLine(dir / "b.txt", [&](std::size_t, std::string_view) { ++count; });
  EXPECT_EQ(count, 1u);  // nothing after the final newline
  test::writeText(dir / "c.txt", "ok\nb\rad\n");
  EXPECT_DATA_ERROR(forEachLine(dir / "c.txt", [](std::size_t, std::string_view) {}), "c.txt:2",
                    "carriage return inside a line");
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
