// RedactSecrets: removes credentials from headers, JSON members, URL queries and known values.
#include "reasonnavi/cache/redact.hpp"

#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/text.hpp"

namespace reasonnavi::cache {
namespace {

constexpr std::string_view kRedacted = "[REDACTED]";

bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '_';
}

struct Span {
  std::size_t begin;
  std::size_t end;
};

// Value spans after "<name>:" (header line or JSON member, optional quotes around the name).
void FindHeaderValues(const std::string& lower, std::string_view name, std::vector<Span>& spans) {
  std::size_t from = 0;
  while (true) {
    const std::size_t at = lower.find(name, from);
    if (at == std::string::npos) return;
    from = at + name.size();
    if (at > 0 && IsNameChar(lower[at - 1])) continue;
    std::size_t i = at + name.size();
    if (i < lower.size() && IsNameChar(lower[i])) continue;
    if (i < lower.size() && lower[i] == '"') ++i;  // JSON member name's closing quote.
    while (i < lower.size() && (lower[i] == ' ' || lower[i] == '\t')) ++i;
    if (i >= lower.size() || lower[i] != ':') continue;
    ++i;
    while (i < lower.size() && (lower[i] == ' ' || lower[i] == '\t')) ++i;
    std::size_t begin = i;
    std::size_t end = i;
    if (i < lower.size() && lower[i] == '"') {  // JSON string value.
      begin = i + 1;
      end = begin;
      while (end < lower.size() && lower[end] != '"') {
        end += lower[end] == '\\' ? 2 : 1;
      }
      end = std::min(end, lower.size());
    } else {  // Header line value, or the rest of a "Name: value" JSON string.
      while (end < lower.size() && lower[end] != '\n' && lower[end] != '\r' && lower[end] != '"' &&
             lower[end] != '\\') {
        ++end;
      }
      while (end > begin && (lower[end - 1] == ' ' || lower[end - 1] == '\t')) --end;
    }
    if (end > begin) spans.push_back({begin, end});
    from = std::max(from, end);
  }
}

// Value spans of "?name=" / "&name=" query parameters.
void FindQueryValues(const std::string& lower, std::string_view name, std::vector<Span>& spans) {
  const std::string needle = std::string(name) + "=";
  std::size_t from = 0;
  while (true) {
    const std::size_t at = lower.find(needle, from);
    if (at == std::string::npos) return;
    from = at + needle.size();
    if (at == 0 || (lower[at - 1] != '?' && lower[at - 1] != '&')) continue;
    std::size_t end = from;
    while (end < lower.size() && lower[end] != '&' && lower[end] != '#' && lower[end] != '"' &&
           lower[end] != '\\' && lower[end] != '\'' &&
           std::isspace(static_cast<unsigned char>(lower[end])) == 0) {
      ++end;
    }
    if (end > from) spans.push_back({from, end});
  }
}

// The user information of "scheme://user:pass@host" URLs: the span between "://" and the '@'
// that comes before the host's first '/', '?', '#', quote or white space.
void FindUrlUserInfo(const std::string& lower, std::vector<Span>& spans) {
  for (std::size_t at = lower.find("://"); at != std::string::npos;
       at = lower.find("://", at + 3)) {
    const std::size_t begin = at + 3;
    std::size_t end = begin;
    while (end < lower.size() && lower[end] != '@' && lower[end] != '/' && lower[end] != '?' &&
           lower[end] != '#' && lower[end] != '"' && lower[end] != '\\' && lower[end] != '\'' &&
           std::isspace(static_cast<unsigned char>(lower[end])) == 0) {
      ++end;
    }
    if (end < lower.size() && lower[end] == '@' && end > begin) spans.push_back({begin, end});
  }
}

}  // namespace

std::string RedactSecrets(std::string_view text, const std::vector<std::string>& known_secrets) {
  std::string current(text);
  // Known values first (they may sit anywhere, e.g. inside an error message).
  for (const std::string& secret : known_secrets) {
    if (secret.size() < 4) continue;
    std::size_t at = 0;
    while ((at = current.find(secret, at)) != std::string::npos) {
      current.replace(at, secret.size(), kRedacted);
      at += kRedacted.size();
    }
  }
  const std::string lower = ToLower(current);
  std::vector<Span> spans;
  for (std::string_view name : {std::string_view("proxy-authorization"),
                                std::string_view("authorization"), std::string_view("x-api-key"),
                                std::string_view("x-goog-api-key"), std::string_view("api-key")}) {
    FindHeaderValues(lower, name, spans);
  }
  for (std::string_view name : {std::string_view("key"), std::string_view("api_key"),
                                std::string_view("apikey"), std::string_view("access_token")}) {
    FindQueryValues(lower, name, spans);
  }
  FindUrlUserInfo(lower, spans);
  if (spans.empty()) return current;
  std::sort(spans.begin(), spans.end(),
            [](const Span& a, const Span& b) { return a.begin < b.begin; });
  std::string out;
  out.reserve(current.size());
  std::size_t pos = 0;
  for (const Span& span : spans) {
    if (span.end <= pos) continue;  // Overlaps an earlier span.
    const std::size_t begin = std::max(span.begin, pos);
    out.append(current, pos, begin - pos);
    if (current.compare(begin, span.end - begin, kRedacted) != 0) {
      out.append(kRedacted);
    } else {
      out.append(current, begin, span.end - begin);
    }
    pos = span.end;
  }
  out.append(current, pos, std::string::npos);
  return out;
}

CallRecord RedactCall(CallRecord call, const std::vector<std::string>& known_secrets) {
  for (std::string* text : {&call.endpoint, &call.model_requested, &call.model_reported,
                            &call.request_json, &call.response_body, &call.finish_raw,
                            &call.request_id, &call.text, &call.reasoning_text, &call.error}) {
    *text = RedactSecrets(*text, known_secrets);
  }
  return call;
}

}  // namespace reasonnavi::cache
