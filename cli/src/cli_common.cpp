#include "cli_common.hpp"

#include <cstdio>

namespace reasonnavi::cli {

int ReportError(const Error& error) {
  std::fprintf(stderr, "reasonnavi: error: %s\n", ToString(error).c_str());
  return error.code == ErrorCode::kInvalidArgument || error.code == ErrorCode::kNotFound
             ? kExitBadInput
             : kExitFailure;
}

std::string JsonQuote(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  out += '"';
  return out;
}

}  // namespace reasonnavi::cli
