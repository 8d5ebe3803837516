// image_io_convert.hpp (private): decoding to and PNG encoding from a cv::Mat, for the code in
// src/ that works on its pixels in OpenCV (renders), so that no copy into an `Image` and no
// RGB <-> BGR conversion is needed. Same checks as DecodeImage, same encoder settings as
// EncodePng.
//
// Encoder settings: the PNG "Sub" row filter and zlib level 1 with the default strategy (LZ77
// matches at any distance). OpenCV's own default is the same filter and level with the RLE
// strategy (matches at distance 1 only); on the renders (flat areas, rows repeated by
// enlargement) the default strategy gives files about half the size in about the same time.
// Lossless either way.
//
// Example:
//   RN_ASSIGN_OR_RETURN(EncodedImage png, internal::EncodePngMat(bgr));
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <span>

#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::preprocess::internal {

// `image` is CV_8UC1 (grey), CV_8UC3 (BGR, OpenCV's order), CV_8UC4 (BGRA) or CV_16UC1; any
// stride. Deterministic. Thread-safe (no shared state).
// Errors: kInvalidArgument (empty or another type); kInternal (OpenCV failure);
//         kResourceExhausted (out of memory).
Result<EncodedImage> EncodePngMat(const cv::Mat& image);

// DecodeImage without the conversion to RGB and the copy: 8 bits per channel, grey (CV_8UC1),
// BGR (CV_8UC3) or BGRA (CV_8UC4, also for grey + alpha). Errors: those of DecodeImage.
Result<cv::Mat> DecodeImageMat(std::span<const std::uint8_t> bytes,
                               std::int64_t max_pixels = kDefaultMaxPixels);

}  // namespace reasonnavi::preprocess::internal
