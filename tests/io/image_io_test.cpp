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

TEST(ImageIo, BothCompressionsRoundTripAndStoredIsTheRawSize) {
  TempDir dir;
  Image gradient(64, 48, 3);
  for (int y = 0; y < gradient.height; ++y) {
    for (int x = 0; x < gradient.width; ++x) {
      gradient.at(x, y, 0) = static_cast<std::uint8_t>(x * 3);
      gradient.at(x, y, 1) = static_cast<std::uint8_t>(y * 5);
      gradient.at(x, y, 2) = static_cast<std::uint8_t>(x + y);
    }
  }
  const Image grey(7, 5, 1, 42);
  for (const PngCompression c : {PngCompression::kFast, PngCompression::kStored}) {
    for (const Image* image : std::initializer_list<const Image*>{&gradient, &grey}) {
      const std::string png = encodePng(*image, c);
      EXPECT_EQ(png, encodePng(*image, c));
      test::writeText(dir / "x.png", png);
      EXPECT_EQ(readImage(dir / "x.png", image->channels), *image);
    }
  }
  // Stored: every byte of every row plus its filter byte, and a fixed overhead of chunks and
  // block headers; the fast mode compresses a smooth image well below that.
  const std::size_t raw = gradient.pixels.size() + static_cast<std::size_t>(gradient.height);
  const std::size_t stored = encodePng(gradient, PngCompression::kStored).size();
  EXPECT_GE(stored, raw);
  EXPECT_LT(stored, raw + 200);
  EXPECT_LT(encodePng(gradient, PngCompression::kFast).size(), raw / 2);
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
