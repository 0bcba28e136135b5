#include "voxmatch/core/image_border.hpp"

#include <gtest/gtest.h>

namespace voxmatch {
namespace {

Camera camera640x480() {
  Camera c;
  c.width_px = 640;
  c.height_px = 480;
  c.K << 320, 0, 320, 0, 320, 240, 0, 0, 1;
  return c;
}

TEST(ImageBorder, AnEdgeWithinTheMarginIsCutThere) {
  const Camera c = camera640x480();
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
