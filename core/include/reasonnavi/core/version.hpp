// reasonnavi/core/version.hpp
//
// The reasonnavi version recorded in bundle provenance and printed by `reasonnavi --version`.
#pragma once

#include <string_view>

namespace reasonnavi {

std::string_view Version();  // e.g. "0.1.0", from the CMake project version.

}  // namespace reasonnavi
