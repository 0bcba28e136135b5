#include "voxmatch/dist/spool.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace voxmatch::dist {
namespace {

TEST(Spool, RecordsComeBackInOrderByteForByte) {
  Spool spool;
  const std::string binary("a\0b\n\xff", 5);
  const std::string large(3'000'000, 'x');
  spool.append("first");
  spool.append("");
  spool.append(binary);
  spool.append(large);
  EXPECT_EQ(spool.records(), 4u);
  EXPECT_EQ(spool.next(), "first");
  EXPECT_EQ(spool.next(), "");
  EXPECT_EQ(spool.next(), binary);
  EXPECT_EQ(spool.next(), large);
  EXPECT_THROW((void)spool.next(), std::out_of_range);
  EXPECT_THROW(spool.append("late"), std::logic_error);
}

TEST(Spool, AnEmptySpoolHasNothingToRead) {
  Spool spool;
  EXPECT_EQ(spool.records(), 0u);
  EXPECT_THROW((void)spool.next(), std::out_of_range);
}

}  // namespace
}  // namespace voxmatch::dist
