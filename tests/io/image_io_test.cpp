#include "voxmatch/io/image_io.hpp"

#include "test_util.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

TEST(ImageIo, PngRoundTripsColourAndGrey) {
  TempDir dir;
  Image colour(5, 3, 3);
  for (std::size_t i = 0; i < colour.pixels.size(); ++i)
    colour.pixels[i] = static_cast<std::uint8_t>(i * 7);
  writePng(dir / "c.png", colour);
  EXPECT_EQ(readImage(dir / "c.png", 3), colour);
  Image grey(4, 4, 1, 9);
  grey.at(2, 1) = 200;
  writePng(dir / "g.png", grey);
  EXPECT_EQ(readImage(dir / "g.png", 1), grey);
  EXPECT_EQ(encodePng(grey), encodePng(grey));
  // A grey file read as colour repeats the value in each channel.
  const Image as_colour = readImage(dir / "g.png", 3);
  EXPECT_EQ(as_colour.at(2, 1, 0), 200);
  EXPECT_EQ(as_colour.at(2, 1, 2), 200);
}

TEST(ImageIo, BadFilesGetOneClearError) {
  TempDir dir;
  EXPECT_DATA_ERROR((void)readImage(dir / "none.png", 3), "none.png", "no such image file");
  EXPECT_DATA_ERROR((void)readImage(dir.path(), 3), dir.path().string(), "not a regular file");
  test::writeText(dir / "junk.png", "junk");
  EXPECT_DATA_ERROR((void)readImage(dir / "junk.png", 3), "junk.png", "cannot decode");
  writePng(dir / "ok.png", Image(8, 8, 3, 1));
  EXPECT_DATA_ERROR((void)readImage(dir / "ok.png", 3, 10), "ok.png", "too large");
  EXPECT_THROW((void)readImage(dir / "ok.png", 2), std::invalid_argument);
  EXPECT_THROW((void)encodePng(Image()), std::invalid_argument);
}

}  // namespace
}  // namespace voxmatch::io
