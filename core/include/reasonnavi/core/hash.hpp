// reasonnavi/core/hash.hpp
//
// SHA-256 (FIPS 180-4), std only: provenance of input files and content-addressed cache keys.
//
// Example:
//   std::string hex = Sha256Hex("abc");  // "ba7816bf..."
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/text.hpp"  // ToHex

namespace reasonnavi {

// Incremental hasher. Not thread-safe; reuse after Finish() needs a new instance.
class Sha256 {
 public:
  Sha256();
  void Update(std::span<const std::uint8_t> bytes);
  void Update(std::string_view text);
  std::array<std::uint8_t, 32> Finish();

 private:
  void Compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

std::string Sha256Hex(std::string_view text);
std::string Sha256Hex(std::span<const std::uint8_t> bytes);
// Streams the file. Errors: kNotFound (missing), kPermissionDenied/kDataLoss (unreadable).
Result<std::string> Sha256File(const std::filesystem::path& path);

}  // namespace reasonnavi
