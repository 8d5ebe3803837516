// reasonnavi/cache/redact.hpp
//
// Credential scrubbing for text that is about to be stored or logged.
//
// Example:
//   std::string safe = RedactSecrets(request_json, {api_key});
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace reasonnavi::cache {

// Removes credentials from text that is about to be stored or logged: the values of
// Authorization, Proxy-Authorization, x-api-key, x-goog-api-key and api-key headers (as
// "Name: value" lines or JSON members, case-insensitive), of key=, api_key=, apikey= and
// access_token= URL query parameters, and every occurrence of each `known_secrets` entry of 4+
// characters. Replaced values read "[REDACTED]". Deterministic; never fails.
std::string RedactSecrets(std::string_view text,
                          const std::vector<std::string>& known_secrets = {});

}  // namespace reasonnavi::cache
