#include "cli_common.hpp"

#include <cstdio>

namespace reasonnavi::cli {

int ReportError(const Error& error) {
  std::fprintf(stderr, "reasonnavi: error: %s\n", ToString(error).c_str());
  return error.code == ErrorCode::kInvalidArgument || error.code == ErrorCode::kNotFound
             ? kExitBadInput
             : kExitFailure;
}

}  // namespace reasonnavi::cli
