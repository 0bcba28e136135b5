#include "voxmatch/io/image_io.hpp"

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

std::string encodePng(const Image& image) {
  if (image.empty() || (image.channels != 1 && image.channels != 3)) {
    throw std::invalid_argument("encodePng: an empty image or one of other than 1 or 3 channels");
  }
  const cv::Mat view(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
                     const_cast<std::uint8_t*>(image.pixels.data()));
  std::vector<unsigned char> bytes;
  // No parameters: OpenCV's fastest PNG mode (the Sub filter, zlib level 1, run-length
  // strategy), several times faster than an explicit level, which tries every filter.
  cv::imencode(".png", view, bytes);
  return {bytes.begin(), bytes.end()};
}

void writePng(const fs::path& file, const Image& image) {
  writeFileAtomically(file, encodePng(image));
}

}  // namespace voxmatch::io
