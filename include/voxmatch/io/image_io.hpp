#pragma once
// Image files: reading them with bounds (a regular file of bounded size, decoded by OpenCV)
// and writing PNG (libpng).

#include <cstdint>
#include <filesystem>
#include <string>

#include "voxmatch/core/image.hpp"

namespace voxmatch::io {

/// The default bound on an image file's size: 64 MiB.
inline constexpr std::uintmax_t kMaxImageFileBytes = 64u << 20;

/// Reads an image (any format OpenCV decodes: PNG, JPEG, …) as 3-channel BGR (`channels` 3)
/// or grey (1). Throws DataError(file, 0, …) when it is missing, not a regular file (a FIFO,
/// a device, a folder), larger than `max_bytes`, or cannot be decoded; std::invalid_argument
/// for channels other than 1 or 3.
[[nodiscard]] Image readImage(const std::filesystem::path& file, int channels,
                              std::uintmax_t max_bytes = kMaxImageFileBytes);

/// How a PNG's pixels are deflated. Both are lossless and read by every PNG decoder.
enum class PngCompression {
  kFast,    ///< zlib level 1 with the Sub filter: about half the raw size for rendered images
  kStored,  ///< deflate's stored blocks: about the raw size (3 bytes per BGR pixel), written
            ///< several times faster; for the many small crops of a dataset
};

/// The PNG encoding of a 1- (grey) or 3-channel (BGR) image, written with libpng; the same
/// pixels give the same bytes on every run. Throws std::invalid_argument for an empty image
/// or another channel count.
[[nodiscard]] std::string encodePng(const Image& image,
                                    PngCompression compression = PngCompression::kFast);

/// Writes encodePng(image) to `file` atomically.
void writePng(const std::filesystem::path& file, const Image& image);

}  // namespace voxmatch::io
