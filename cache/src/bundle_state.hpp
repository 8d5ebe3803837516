// bundle_state.hpp (private): what a Bundle owns, shared with the goal, call, decision and
// review stores.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "reasonnavi/core/result.hpp"
#include "sqlite_db.hpp"

namespace reasonnavi::cache::detail {

struct BundleState {
  std::unique_ptr<sql::Connection> db;
  std::filesystem::path path;
  bool read_only = false;

  // kPermissionDenied naming the file when opened read-only.
  Status RequireWritable(std::string_view what) const {
    if (!read_only) return OkStatus();
    return MakeError(ErrorCode::kPermissionDenied, path.string(), ": bundle opened read-only, ",
                     "cannot ", what);
  }
};

}  // namespace reasonnavi::cache::detail
