#include "voxmatch/core/image_border.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace voxmatch {
namespace {

TEST(ImageBorder, AnEdgeWithinTheMarginIsCutThere) {
  const Camera c = test::pinholeCamera(320);
  EXPECT_FALSE(borderCut({100, 100, 200, 200}, c).any());
  const BorderCut left = borderCut({2.0, 100, 200, 200}, c);
  EXPECT_TRUE(left.left);
  EXPECT_FALSE(left.top || left.right || left.bottom);
  EXPECT_FALSE(borderCut({2.01, 100, 200, 200}, c).any());
  const BorderCut corner = borderCut({300, 300, 638.0, 478.5}, c);
  EXPECT_TRUE(corner.right);
  EXPECT_TRUE(corner.bottom);
  EXPECT_FALSE(corner.left || corner.top);
  EXPECT_FALSE(borderCut({300, 300, 637.9, 477.9}, c).any());
  // A wider margin cuts more.
  EXPECT_TRUE(borderCut({10, 100, 200, 200}, c, 10.0).left);
  EXPECT_TRUE(borderCut({100, 0, 200, 200}, c, 0.0).top);
}

}  // namespace
}  // namespace voxmatch
