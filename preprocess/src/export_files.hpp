// export_files.hpp (private): the atomic file writes every export shares (export.cpp,
// nav2_export.cpp). Each creates missing parent directories and writes "<path>.tmp", then renames
// it over `path`, so a failure leaves no partial file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::preprocess::internal {

// Errors: kPermissionDenied (cannot create the parent directory or write `path`).
Status WriteFileAtomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
// Errors: those of WriteFileAtomically.
Status WriteTextAtomically(const std::filesystem::path& path, std::string_view text);

}  // namespace reasonnavi::preprocess::internal
