// reasonnavi/preprocess/image_io.hpp
//
// Image bytes in and out without cv::Mat in any public signature: decode any format OpenCV
// reads (PNG, JPEG, PGM/PPM, BMP, TIFF, ...) into an 8-bit `Image`, encode PNG (8-bit grey, RGB
// or RGBA, and 16-bit grey), read and write files. The header is probed before decoding, so a
// file that claims more than `max_pixels` is refused without allocating its pixels, and a
// truncated PNG/JPEG/PGM/BMP is reported as such instead of being decoded into garbage.
//
// Example:
//   RN_ASSIGN_OR_RETURN(Image img, ReadImageFile("plan.png"));   // RGB or grey
//   RN_ASSIGN_OR_RETURN(EncodedImage png, EncodePng(img));
//   RN_RETURN_IF_ERROR(WritePng("copy.png", img));
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::preprocess {

// Default upper bound on width * height of any decoded image (8192 x 8192).
inline constexpr std::int64_t kDefaultMaxPixels = std::int64_t{1} << 26;

// What the file header says, read without decoding the pixels.
struct ImageHeader {
  std::string format;       // "png", "jpeg", "pnm", "bmp", or "other" (left to OpenCV).
  std::int64_t width = 0;   // [px]; 0 if the format is "other".
  std::int64_t height = 0;  // [px]
};

// Reads the dimensions from a PNG IHDR, JPEG SOFn, PNM (P1..P6) or BMP header, and checks the
// data is not obviously truncated (PNG without IEND, JPEG without EOI, PNM/BMP shorter than
// its pixel data). Unknown formats come back as "other" with 0 x 0.
// Errors: kInvalidArgument (empty, truncated or malformed header, zero size).
Result<ImageHeader> ProbeImageHeader(std::span<const std::uint8_t> bytes);

// Decodes to 8 bits per channel: grey stays 1 channel, colour becomes RGB (3), colour with
// alpha RGBA (4); 16-bit samples are scaled by 1/257. Deterministic.
// Errors: kInvalidArgument (empty, truncated, undecodable bytes);
//         kResourceExhausted (header says more than max_pixels; nothing is allocated).
Result<Image> DecodeImage(std::span<const std::uint8_t> bytes,
                          std::int64_t max_pixels = kDefaultMaxPixels);

// PNG with 1, 3 (RGB) or 4 (RGBA) channels of 8 bits. Fast lossless settings (Sub row filter,
// zlib level 1, default strategy: about 10 ms per RGB megapixel). Deterministic; thread-safe.
// Errors: kInvalidArgument (channels not 1/3/4, pixel count not width*height*channels, empty).
Result<EncodedImage> EncodePng(const Image& image);

// 16-bit greyscale PNG of a raster (e.g. room labels).
// Errors: kInvalidArgument (empty raster or data size differs from rows*cols).
Result<EncodedImage> EncodePng16(const Raster<std::uint16_t>& raster);

// Reads the whole file and decodes it; messages name the path.
// Errors: kNotFound (missing), kInvalidArgument (empty, not a regular file, undecodable),
//         kResourceExhausted (larger than max_pixels), kPermissionDenied (unreadable).
Result<Image> ReadImageFile(const std::filesystem::path& path,
                            std::int64_t max_pixels = kDefaultMaxPixels);

// A 16-bit greyscale PNG file as stored (no scaling), e.g. a 16UC1 depth image in mm.
// Errors: those of ReadImageFile, plus kInvalidArgument (not a PNG, or not 16-bit grey: the
// message names the file and what it holds).
Result<Raster<std::uint16_t>> ReadPng16(const std::filesystem::path& path,
                                        std::int64_t max_pixels = kDefaultMaxPixels);

// Reads a file into memory. Errors as ReadImageFile, without the decoding ones.
Result<std::vector<std::uint8_t>> ReadFileBytes(const std::filesystem::path& path);

// Writes bytes to `path` (replacing it). Errors: kPermissionDenied (cannot open or write).
Status WriteFileBytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

// 8-bit PNG file. Errors: as EncodePng, plus kPermissionDenied (unwritable path).
Status WritePng(const std::filesystem::path& path, const Image& image);

// 16-bit grey PNG file. Errors: as EncodePng16, plus kPermissionDenied (unwritable path).
Status WritePng16(const std::filesystem::path& path, const Raster<std::uint16_t>& raster);

}  // namespace reasonnavi::preprocess
