#include "voxmatch/io/image_io.hpp"

#include <png.h>
#include <zlib.h>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "voxmatch/core/error.hpp"
#include "voxmatch/io/atomic_file.hpp"

namespace voxmatch::io {
namespace fs = std::filesystem;

Image readImage(const fs::path& file, int channels, std::uintmax_t max_bytes) {
  if (channels != 1 && channels != 3) throw std::invalid_argument("readImage: channels 1 or 3");
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (ec || !fs::exists(status)) throw DataError(file, 0, "no such image file");
  if (!fs::is_regular_file(status)) throw DataError(file, 0, "image is not a regular file");
  const std::uintmax_t bytes = fs::file_size(file, ec);
  if (ec) throw DataError(file, 0, "cannot read the image", ec.message());
  if (bytes > max_bytes) {
    throw DataError(file, 0,
                    "image file too large (at most " + std::to_string(max_bytes) + " bytes)",
                    std::to_string(bytes));
  }
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> data((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw DataError(file, 0, "cannot read the image");
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(data, channels == 3 ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty() || decoded.depth() != CV_8U) {
    throw DataError(file, 0, "cannot decode the image (not an 8-bit image OpenCV reads)");
  }
  Image image(decoded.cols, decoded.rows, channels);
  for (int y = 0; y < decoded.rows; ++y) {
    const unsigned char* row = decoded.ptr<unsigned char>(y);
    std::copy(row, row + static_cast<std::ptrdiff_t>(decoded.cols) * channels,
              image.pixels.begin() + static_cast<std::ptrdiff_t>(y) * decoded.cols * channels);
  }
  return image;
}

namespace {

// libpng's callbacks: output appended to a string; errors (only misuse or exhausted memory
// when writing to memory) thrown.
void appendToString(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))
      ->append(reinterpret_cast<const char*>(data), length);
}
void noFlush(png_structp) {}
[[noreturn]] void throwPngError(png_structp, png_const_charp message) {
  throw std::runtime_error(std::string("libpng: ") + message);
}
void ignorePngWarning(png_structp, png_const_charp) {}

struct PngWriteStruct {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngWriteStruct() {
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, throwPngError, ignorePngWarning);
    if (!png) throw std::bad_alloc();
    info = png_create_info_struct(png);
    if (!info) {
      png_destroy_write_struct(&png, nullptr);
      throw std::bad_alloc();
    }
  }
  ~PngWriteStruct() { png_destroy_write_struct(&png, &info); }
  PngWriteStruct(const PngWriteStruct&) = delete;
  PngWriteStruct& operator=(const PngWriteStruct&) = delete;
};

}  // namespace

std::string encodePng(const Image& image, PngCompression compression) {
  if (image.empty() || (image.channels != 1 && image.channels != 3)) {
    throw std::invalid_argument("encodePng: an empty image or one of other than 1 or 3 channels");
  }
  std::string bytes;
  bytes.reserve(image.pixels.size() + static_cast<std::size_t>(image.height) + 1024);
  PngWriteStruct w;
  png_set_write_fn(w.png, &bytes, appendToString, noFlush);
  png_set_IHDR(w.png, w.info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8,
               image.channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (compression == PngCompression::kStored) {
    png_set_filter(w.png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_compression_level(w.png, Z_NO_COMPRESSION);
    // Stored blocks use no match hash: the smallest one is cheapest to clear for each image
    // (the blocks are then shorter: about 1 % more bytes).
    png_set_compression_mem_level(w.png, 1);
  } else {
    png_set_filter(w.png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(w.png, Z_BEST_SPEED);
    png_set_compression_strategy(w.png, Z_RLE);
  }
  png_write_info(w.png, w.info);
  if (image.channels == 3) png_set_bgr(w.png);  // Image holds BGR; PNG stores RGB
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * image.channels;
  for (int y = 0; y < image.height; ++y) {
    png_write_row(w.png, image.pixels.data() + static_cast<std::size_t>(y) * row_bytes);
  }
  png_write_end(w.png, nullptr);
  return bytes;
}

void writePng(const fs::path& file, const Image& image) {
  writeFileAtomically(file, encodePng(image));
}

}  // namespace voxmatch::io
