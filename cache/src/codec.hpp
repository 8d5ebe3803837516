// codec.hpp (private): compact, portable (little-endian) encodings of the site model's arrays
// as stored in BLOB columns, and the transform text format.
//
// polygon BLOB: u32 ring count (>= 1; ring 0 is the outer boundary, then the holes), then per
//               ring u32 vertex count and count x (f64 x, f64 y).
// doors BLOB:   n x (f64 ax, f64 ay, f64 bx, f64 by).
// room_labels:  rows*cols x i32.
// transform:    JSON array text "[m00,m01,m02,m10,m11,m12]" printed with 17 significant digits.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/text.hpp"

namespace reasonnavi::cache::codec {

std::vector<std::uint8_t> EncodePolygon(const PolygonWithHoles2& polygon);
Result<PolygonWithHoles2> DecodePolygon(std::span<const std::uint8_t> bytes);

std::vector<std::uint8_t> EncodeSegments(const std::vector<Segment2>& segments);
Result<std::vector<Segment2>> DecodeSegments(std::span<const std::uint8_t> bytes);

std::vector<std::uint8_t> EncodeInt32s(const std::vector<std::int32_t>& values);
Result<std::vector<std::int32_t>> DecodeInt32s(std::span<const std::uint8_t> bytes);

std::string EncodeAffine(const Affine2& affine);
Result<Affine2> DecodeAffine(const std::string& text);

// "%.17g": round-trips every finite double exactly.
std::string FormatDouble(double value);

// Minimal JSON for string arrays: ["a","b"] with \" \\ \n \t \r \uXXXX (control) escapes.
std::string EncodeStringArray(const std::vector<std::string>& values);
Result<std::vector<std::string>> DecodeStringArray(const std::string& text);

}  // namespace reasonnavi::cache::codec
