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

#include "reasonnavi/cache/call_record.hpp"

namespace reasonnavi::cache {

// Removes credentials from text that is about to be stored or logged: the values of
// Authorization, Proxy-Authorization, x-api-key, x-goog-api-key and api-key headers (as
// "Name: value" lines or JSON members, case-insensitive), of key=, api_key=, apikey= and
// access_token= URL query parameters, the user information of URLs ("http://user:pass@host"
// becomes "http://[REDACTED]@host"), and every occurrence of each `known_secrets` entry of 4+
// characters. Replaced values read "[REDACTED]". Deterministic; never fails.
std::string RedactSecrets(std::string_view text,
                          const std::vector<std::string>& known_secrets = {});

// The call with RedactSecrets applied to every text it holds (endpoint, request, response,
// answer, reasoning, error, finish string, request id, model names): the one scrub that every
// record passes before it is returned, stored or served, since a provider may echo a key in any
// of them.
CallRecord RedactCall(CallRecord call, const std::vector<std::string>& known_secrets = {});

}  // namespace reasonnavi::cache
