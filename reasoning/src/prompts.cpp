// Prompt templates embedded at build time (generated embedded_prompts.cpp) and their rendering.
#include "reasonnavi/reasoning/prompts.hpp"

#include <cstdlib>
#include <utility>

namespace reasonnavi::reasoning {
namespace detail {
const std::vector<std::pair<std::string_view, std::string_view>>& EmbeddedPrompts();
}

Result<PromptTemplate> ParsePromptTemplate(std::string name, std::string_view text) {
  const auto eol = text.find('\n');
  const std::string_view first = text.substr(0, eol);
  constexpr std::string_view kPrefix = "version:";
  if (first.substr(0, kPrefix.size()) != kPrefix) {
    return MakeError(ErrorCode::kInvalidArgument, "prompt template '", name,
                     "': first line must be 'version: N'");
  }
  const std::string number(first.substr(kPrefix.size()));
  char* end = nullptr;
  const long version = std::strtol(number.c_str(), &end, 10);
  while (end != nullptr && (*end == ' ' || *end == '\r')) ++end;
  if (end == number.c_str() || (end != nullptr && *end != '\0') || version < 1) {
    return MakeError(ErrorCode::kInvalidArgument, "prompt template '", name, "': bad version '",
                     number, "'");
  }
  PromptTemplate t;
  t.name = std::move(name);
  t.version = static_cast<int>(version);
  t.body = eol == std::string_view::npos ? "" : std::string(text.substr(eol + 1));
  while (!t.body.empty() && (t.body.back() == '\n' || t.body.back() == '\r')) t.body.pop_back();
  return t;
}

Result<PromptTemplate> GetPrompt(std::string_view name) {
  for (const auto& [stem, text] : detail::EmbeddedPrompts()) {
    if (stem == name) return ParsePromptTemplate(std::string(stem), text);
  }
  return MakeError(ErrorCode::kNotFound, "no prompt template named '", std::string(name), "'");
}

std::vector<std::string> PromptNames() {
  std::vector<std::string> names;
  for (const auto& entry : detail::EmbeddedPrompts()) names.emplace_back(entry.first);
  return names;
}

Result<std::string> RenderPrompt(const PromptTemplate& prompt,
                                 const std::map<std::string, std::string>& values) {
  std::string out;
  out.reserve(prompt.body.size() + 256);
  std::size_t pos = 0;
  for (;;) {
    const auto open = prompt.body.find("{{", pos);
    if (open == std::string::npos) break;
    const auto close = prompt.body.find("}}", open + 2);
    if (close == std::string::npos) {
      return MakeError(ErrorCode::kInvalidArgument, "prompt '", prompt.id(),
                       "': unterminated placeholder");
    }
    out.append(prompt.body, pos, open - pos);
    const std::string key = prompt.body.substr(open + 2, close - open - 2);
    auto it = values.find(key);
    if (it == values.end()) {
      return MakeError(ErrorCode::kInvalidArgument, "prompt '", prompt.id(),
                       "': no value for placeholder {{", key, "}}");
    }
    out += it->second;
    pos = close + 2;
  }
  out.append(prompt.body, pos);
  return out;
}

}  // namespace reasonnavi::reasoning
