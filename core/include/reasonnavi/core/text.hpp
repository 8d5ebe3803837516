// reasonnavi/core/text.hpp
//
// The small text helpers every module needs: ASCII lower-casing, JSON string and number
// literals for hand-written JSON (modules without a JSON library), and lower-case hex.
//
// Example:
//   std::string body = "{\"name\":" + JsonQuote(name) + ",\"area\":" + JsonNumber(area) + "}";
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace reasonnavi {

// ASCII only: bytes >= 0x80 (UTF-8 sequences) are kept as they are.
std::string ToLower(std::string_view text);

// A JSON string literal, quotes included: escapes ", \, and control characters (\n, \r, \t,
// else \u00XX). UTF-8 passes through unchanged.
std::string JsonQuote(std::string_view text);

// The shortest decimal form that reads back to the same double; non-finite values become
// `null` (JSON has no NaN or infinity).
std::string JsonNumber(double value);

std::string ToHex(std::span<const std::uint8_t> bytes);  // Lower-case, two digits a byte.

}  // namespace reasonnavi
