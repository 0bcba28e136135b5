#include "voxmatch/core/error.hpp"

#include <gtest/gtest.h>

namespace voxmatch {
namespace {

TEST(DataError, FormatsFileLineMessageAndValue) {
  const DataError e("a/detections.csv", 7, "malformed number", "1.2.3");
  EXPECT_STREQ(e.what(), "a/detections.csv:7: malformed number (1.2.3)");
  EXPECT_EQ(e.line(), 7u);
  EXPECT_EQ(e.value(), "1.2.3");
  EXPECT_EQ(e.file(), "a/detections.csv");
}

TEST(DataError, LeavesOutLineZeroAndEmptyValue) {
  EXPECT_STREQ(DataError("camera.yaml", 0, "file not found").what(), "camera.yaml: file not found");
}

TEST(DataError, IsAlwaysOneLine) {
  EXPECT_STREQ(DataError("c.yaml", 3, "bad\nnode", "rows: 1\ncols: 5\n").what(),
               "c.yaml:3: bad node (rows: 1 cols: 5)");
}

TEST(DataError, CutsALongValueAndSaysHowLongItWas) {
  const std::string line(50'000'000, 'x');
  const DataError e("f.csv", 2, "malformed number", line);
  const std::string what = e.what();
  EXPECT_LT(what.size(), 300u);
  EXPECT_NE(what.find("[50000000 bytes in all]"), std::string::npos) << what;
  EXPECT_EQ(e.value().size(), line.size());  // the value itself is kept whole
}

TEST(DataError, CutsAtACharacterBoundary) {
  std::string value(kMaxEchoedBytes - 1, 'a');
  value += "\xC3\xA9\xC3\xA9";  // é é: the cut falls inside the first
  const std::string what = DataError("f", 0, "m", value).what();
  EXPECT_NE(what.find(std::string(kMaxEchoedBytes - 1, 'a') + "… ["), std::string::npos) << what;
}

TEST(OptionError, NamesTheOption) {
  const OptionError e("max_depth_m", "must be positive", "-1");
  EXPECT_STREQ(e.what(), "option max_depth_m: must be positive (-1)");
  EXPECT_EQ(e.option(), "max_depth_m");
}

}  // namespace
}  // namespace voxmatch
