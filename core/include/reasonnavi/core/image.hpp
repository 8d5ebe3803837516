// reasonnavi/core/image.hpp
//
// A decoded 8-bit image that crosses module boundaries without exposing cv::Mat, and encoded
// image bytes (PNG) as stored in the site bundle and sent to MLLMs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace reasonnavi {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 3;                  // 1 (grey), 3 (RGB) or 4 (RGBA); interleaved, row 0 on top.
  std::vector<std::uint8_t> pixels;  // width * height * channels bytes.

  std::size_t size_bytes() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
           static_cast<std::size_t>(channels);
  }
  bool operator==(const Image&) const = default;
};

using EncodedImage = std::vector<std::uint8_t>;  // A complete PNG (or JPEG) file in memory.

}  // namespace reasonnavi
