// Shared by the subcommands: turning an Error into a message and an exit code.
#pragma once

#include <string>
#include <string_view>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/text.hpp"

namespace reasonnavi::cli {

// Exit codes: 0 success, 1 failure of the job, 2 bad usage or bad input.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

// Prints "reasonnavi: error: <message>" to stderr; returns kExitBadInput for kInvalidArgument
// and kNotFound (the user can fix the input), kExitFailure otherwise.
int ReportError(const Error& error);

}  // namespace reasonnavi::cli
