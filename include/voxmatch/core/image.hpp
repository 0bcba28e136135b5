#pragma once
// An 8-bit image in memory: rows top to bottom, pixels left to right, channels interleaved
// (B, G, R for colour, as OpenCV stores them). The library's own image type, so that its
// public headers do not expose OpenCV's.

#include <cstdint>
#include <vector>

namespace voxmatch {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;  ///< 1 (grey, masks) or 3 (BGR)
  std::vector<std::uint8_t> pixels;

  Image() = default;
  /// A width × height image of `channels` channels, every value `fill`.
  Image(int w, int h, int c, std::uint8_t fill = 0)
      : width(w),
        height(h),
        channels(c),
        pixels(
            static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(c),
            fill) {}

  [[nodiscard]] bool empty() const { return pixels.empty(); }
  /// Channel `c` of pixel (x, y); no bounds check.
  [[nodiscard]] std::uint8_t at(int x, int y, int c = 0) const { return pixels[index(x, y, c)]; }
  [[nodiscard]] std::uint8_t& at(int x, int y, int c = 0) { return pixels[index(x, y, c)]; }

  friend bool operator==(const Image&, const Image&) = default;

 private:
  [[nodiscard]] std::size_t index(int x, int y, int c) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
            static_cast<std::size_t>(x)) *
               static_cast<std::size_t>(channels) +
           static_cast<std::size_t>(c);
  }
};

}  // namespace voxmatch
