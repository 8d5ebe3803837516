// Dialect adapters (request JSON per provider), the reply normaliser and the MLLM client with
// retries, rate limits, the call cache and one-shot parameter repair (mllm_apis.md §1, §5).
#include "reasonnavi/reasoning/chat.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <cctype>
#include <functional>
#include <nlohmann/json.hpp>

#include "reasonnavi/cache/redact.hpp"
#include "reasonnavi/core/hash.hpp"

namespace reasonnavi::reasoning {
namespace {

using nlohmann::json;

constexpr int kCacheSchemaVersion = 1;

std::string Base64(const EncodedImage& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.resize((bytes.size() + 2) / 3 * 4);
  std::size_t o = 0;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) |
                            std::uint32_t{bytes[i + 2]};
    out[o++] = kAlphabet[(v >> 18) & 63];
    out[o++] = kAlphabet[(v >> 12) & 63];
    out[o++] = kAlphabet[(v >> 6) & 63];
    out[o++] = kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    std::uint32_t v = std::uint32_t{bytes[i]} << 16;
    if (i + 1 < bytes.size()) v |= std::uint32_t{bytes[i + 1]} << 8;
    out[o++] = kAlphabet[(v >> 18) & 63];
    out[o++] = kAlphabet[(v >> 12) & 63];
    out[o++] = i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out[o++] = '=';
  }
  return out;
}

// SHA-256 of image bytes through OpenSSL (SHA-NI / assembly: ~10x the std-only core hasher on a
// 1 MiB PNG); identical output to reasonnavi::Sha256Hex.
std::string FastSha256Hex(const EncodedImage& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &size, EVP_sha256(), nullptr) != 1 ||
      size != 32) {
    return Sha256Hex(bytes);
  }
  return ToHex(std::span<const std::uint8_t>(digest, size));
}

// The image as it goes into the body: base64 (real) or a sha256 placeholder (redacted/key).
using ImageText = std::function<std::string(const EncodedImage&)>;

std::string MimeOf(const EncodedImage& bytes) {
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8) return "image/jpeg";
  return "image/png";
}

// Parameter repairs learnt from a 400 naming a parameter (mllm_apis.md §1.8).
struct Repairs {
  bool drop_temperature = false;
  bool drop_seed = false;
  bool drop_reasoning_effort = false;
  std::string token_limit_field;  // Non-empty: use this instead.
};

// Appends the turns as messages: an assistant turn as plain text, a user turn as content parts,
// its images (each through `image_part`) before its text (OpenAI and Anthropic).
json AppendPartMessages(json messages, const Conversation& c,
                        const std::function<json(const EncodedImage&)>& image_part) {
  for (const ChatTurn& turn : c.turns) {
    if (turn.role == Role::kAssistant) {
      messages.push_back({{"role", "assistant"}, {"content", turn.text}});
      continue;
    }
    json content = json::array();
    for (const EncodedImage& png : turn.images) content.push_back(image_part(png));
    content.push_back({{"type", "text"}, {"text", turn.text}});
    messages.push_back({{"role", "user"}, {"content", std::move(content)}});
  }
  return messages;
}

json OpenAiBody(const ModelConfig& m, const Conversation& c, const ImageText& image,
                const Repairs& r) {
  json messages = json::array();
  if (!c.system.empty()) messages.push_back({{"role", "system"}, {"content", c.system}});
  messages = AppendPartMessages(std::move(messages), c, [&](const EncodedImage& png) -> json {
    return {
        {"type", "image_url"},
        {"image_url",
         {{"url", "data:" + MimeOf(png) + ";base64," + image(png)}, {"detail", m.image_detail}}}};
  });
  json body = {{"model", m.model}, {"messages", std::move(messages)}};
  const std::string field = r.token_limit_field.empty() ? m.token_limit_field : r.token_limit_field;
  body[field] = m.max_output_tokens;
  if (m.send_temperature && !r.drop_temperature) body["temperature"] = m.temperature;
  if (m.seed && !r.drop_seed) body["seed"] = *m.seed;
  if (!m.reasoning_effort.empty() && !r.drop_reasoning_effort) {
    body["reasoning_effort"] = m.reasoning_effort;
  }
  return body;
}

json GeminiBody(const ModelConfig& m, const Conversation& c, const ImageText& image,
                const Repairs& r) {
  json contents = json::array();
  for (const ChatTurn& turn : c.turns) {
    json parts = json::array();
    for (const EncodedImage& png : turn.images) {
      parts.push_back({{"inlineData", {{"mimeType", MimeOf(png)}, {"data", image(png)}}}});
    }
    parts.push_back({{"text", turn.text}});
    contents.push_back(
        {{"role", turn.role == Role::kUser ? "user" : "model"}, {"parts", std::move(parts)}});
  }
  json config = {{"maxOutputTokens", m.max_output_tokens}};
  if (m.send_temperature && !r.drop_temperature) config["temperature"] = m.temperature;
  if (m.seed && !r.drop_seed) config["seed"] = *m.seed;
  if (m.thinking_budget)
    config["thinkingConfig"] = {{"thinkingBudget", *m.thinking_budget}};
  else if (!m.reasoning_effort.empty() && !r.drop_reasoning_effort) {
    std::string level = m.reasoning_effort;
    std::transform(level.begin(), level.end(), level.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
    config["thinkingConfig"] = {{"thinkingLevel", level}};
  }
  json body = {{"contents", std::move(contents)}, {"generationConfig", std::move(config)}};
  if (!c.system.empty()) body["systemInstruction"] = {{"parts", {{{"text", c.system}}}}};
  return body;
}

json AnthropicBody(const ModelConfig& m, const Conversation& c, const ImageText& image,
                   const Repairs& r) {
  json messages = AppendPartMessages(json::array(), c, [&](const EncodedImage& png) -> json {
    return {{"type", "image"},
            {"source", {{"type", "base64"}, {"media_type", MimeOf(png)}, {"data", image(png)}}}};
  });
  json body = {
      {"model", m.model}, {"max_tokens", m.max_output_tokens}, {"messages", std::move(messages)}};
  if (!c.system.empty()) body["system"] = c.system;
  bool thinking = false;
  if (m.thinking_budget && *m.thinking_budget > 0) {
    body["thinking"] = {{"type", "enabled"}, {"budget_tokens", *m.thinking_budget}};
    thinking = true;
  } else if (!m.reasoning_effort.empty() && !r.drop_reasoning_effort) {
    body["thinking"] = {{"type", "adaptive"}};
    body["output_config"] = {{"effort", m.reasoning_effort}};
    thinking = true;
  }
  // Extended thinking does not accept a temperature other than the default.
  if (m.send_temperature && !r.drop_temperature && !thinking) body["temperature"] = m.temperature;
  return body;
}

json OllamaBody(const ModelConfig& m, const Conversation& c, const ImageText& image,
                const Repairs& r) {
  json messages = json::array();
  if (!c.system.empty()) messages.push_back({{"role", "system"}, {"content", c.system}});
  for (const ChatTurn& turn : c.turns) {
    json message = {{"role", turn.role == Role::kUser ? "user" : "assistant"},
                    {"content", turn.text}};
    if (!turn.images.empty()) {
      json images = json::array();
      for (const EncodedImage& png : turn.images) images.push_back(image(png));
      message["images"] = std::move(images);
    }
    messages.push_back(std::move(message));
  }
  json options = {{"num_predict", m.max_output_tokens}, {"num_ctx", m.num_ctx}};
  if (m.send_temperature && !r.drop_temperature) options["temperature"] = m.temperature;
  if (m.seed && !r.drop_seed) options["seed"] = *m.seed;
  json body = {{"model", m.model},
               {"stream", false},
               {"messages", std::move(messages)},
               {"options", std::move(options)},
               {"keep_alive", "5m"}};
  body["think"] = m.reasoning_effort.empty() || r.drop_reasoning_effort ? json(false)
                                                                        : json(m.reasoning_effort);
  return body;
}

json BuildBody(const ModelConfig& m, const Conversation& c, const ImageText& image,
               const Repairs& r) {
  switch (m.api) {
    case ApiKind::kOpenAiChat:
      return OpenAiBody(m, c, image, r);
    case ApiKind::kGemini:
      return GeminiBody(m, c, image, r);
    case ApiKind::kAnthropic:
      return AnthropicBody(m, c, image, r);
    case ApiKind::kOllama:
      return OllamaBody(m, c, image, r);
    case ApiKind::kBuiltinPrior:
      break;
  }
  return json::object();
}

std::string EndpointOf(const ModelConfig& m) {
  switch (m.api) {
    case ApiKind::kOpenAiChat:
      return m.base_url + "/chat/completions";
    case ApiKind::kGemini:
      return m.base_url + "/models/" + m.model + ":generateContent";
    case ApiKind::kAnthropic:
      return m.base_url + "/v1/messages";
    case ApiKind::kOllama:
      return m.base_url + "/api/chat";
    case ApiKind::kBuiltinPrior:
      break;
  }
  return "";
}

// The body with each "sha256:<hex>" placeholder of `placeholders` replaced by the image's base64
// (base64 needs no JSON escaping, so the large strings never pass through the JSON serialiser).
std::string SpliceImages(const std::string& redacted_json,
                         const std::map<std::string, const EncodedImage*>& placeholders) {
  std::string body;
  std::size_t base64_size = 0;
  for (const auto& entry : placeholders) base64_size += (entry.second->size() + 2) / 3 * 4;
  body.reserve(redacted_json.size() + placeholders.size() * 16 + base64_size);
  constexpr std::size_t kTokenSize = 7 + 64;  // "sha256:" + hex
  std::size_t pos = 0;
  for (std::size_t at = redacted_json.find("sha256:"); at != std::string::npos;
       at = redacted_json.find("sha256:", at + 1)) {
    if (at < pos) continue;
    auto it = placeholders.find(redacted_json.substr(at, kTokenSize));
    if (it == placeholders.end()) continue;
    body.append(redacted_json, pos, at - pos);
    body += Base64(*it->second);
    pos = at + kTokenSize;
  }
  body.append(redacted_json, pos);
  return body;
}

// Content type, accept, and the provider's credential and version headers.
std::vector<std::pair<std::string, std::string>> HeadersFor(ApiKind api, std::string_view api_key) {
  std::vector<std::pair<std::string, std::string>> headers = {{"Content-Type", "application/json"},
                                                              {"Accept", "application/json"}};
  const std::string key(api_key);
  switch (api) {
    case ApiKind::kOpenAiChat:
    case ApiKind::kOllama:
      if (!key.empty()) headers.emplace_back("Authorization", "Bearer " + key);
      break;
    case ApiKind::kGemini:
      if (!key.empty()) headers.emplace_back("x-goog-api-key", key);
      break;
    case ApiKind::kAnthropic:
      if (!key.empty()) headers.emplace_back("x-api-key", key);
      headers.emplace_back("anthropic-version", "2023-06-01");
      break;
    case ApiKind::kBuiltinPrior:
      break;
  }
  return headers;
}

Result<BuiltRequest> Build(const ModelConfig& model, const Conversation& conversation,
                           std::string_view api_key,
                           const std::map<std::string, std::string>& key_fields,
                           const Repairs& repairs) {
  if (model.is_builtin()) {
    return MakeError(ErrorCode::kInvalidArgument, "model '", model.name,
                     "' is the built-in prior: it makes no HTTP requests");
  }
  RN_RETURN_IF_ERROR(Validate(model));
  if (conversation.turns.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "conversation has no turns");
  }
  // The body is built once with "sha256:<hex>" placeholders (the stored, redacted form); the
  // base64 of each image is then spliced into the dumped text.
  std::map<std::string, const EncodedImage*> placeholders;
  const ImageText redacted = [&placeholders](const EncodedImage& png) {
    std::string token = "sha256:" + FastSha256Hex(png);
    placeholders.emplace(token, &png);
    return token;
  };
  BuiltRequest out;
  out.http.url = EndpointOf(model);
  const json redacted_body = BuildBody(model, conversation, redacted, repairs);
  out.redacted_json = redacted_body.dump();
  out.http.body = SpliceImages(out.redacted_json, placeholders);
  out.http.headers = HeadersFor(model.api, api_key);
  out.http.connect_timeout = model.connect_timeout;
  out.http.total_timeout = model.timeout;
  out.http.max_response_bytes = model.max_response_bytes;
  // nlohmann::json objects are std::map-backed: dump() sorts keys, so this is canonical JSON.
  json key = {{"v", kCacheSchemaVersion}, {"api", std::string(ApiKindName(model.api))},
              {"endpoint", out.http.url}, {"model", model.model},
              {"body", redacted_body},    {"fields", key_fields}};
  out.cache_key = Sha256Hex(key.dump());
  return out;
}

std::string Trim(std::string_view s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string_view::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(a, b - a + 1));
}

std::int64_t IntAt(const json& j, std::initializer_list<const char*> path) {
  const json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return 0;
    at = &(*at)[key];
  }
  return at->is_number_integer() ? at->get<std::int64_t>() : 0;
}

std::string StringAt(const json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_string()) return j[key].get<std::string>();
  return "";
}

std::string HeaderOr(const HttpResponse& r, const char* name) {
  auto it = r.headers.find(name);
  return it == r.headers.end() ? "" : it->second;
}

FinishReason OpenAiFinish(const std::string& raw, bool refused) {
  if (refused) return FinishReason::kRefusal;
  if (raw == "stop") return FinishReason::kStop;
  if (raw == "length") return FinishReason::kLength;
  if (raw == "content_filter") return FinishReason::kContentFilter;
  return FinishReason::kOther;
}

// The text of an OpenAI message: a string, or the "text" parts of an array.
std::string OpenAiContent(const json& message) {
  if (!message.contains("content")) return "";
  const json& content = message["content"];
  if (content.is_string()) return content.get<std::string>();
  std::string text;
  if (content.is_array()) {
    for (const json& part : content) {
      if (part.is_object() && part.value("type", "") == "text") text += StringAt(part, "text");
    }
  }
  return text;
}

Result<Reply> ParseOpenAi(const json& j, const HttpResponse& http) {
  if (!j.contains("choices") || !j["choices"].is_array() || j["choices"].empty()) {
    return MakeError(ErrorCode::kDataLoss, "OpenAI-style reply has no choices[0]");
  }
  const json& choice = j["choices"][0];
  const json message = choice.value("message", json::object());
  Reply out;
  out.text = OpenAiContent(message);
  out.reasoning_text = StringAt(message, "reasoning");
  if (out.reasoning_text.empty()) out.reasoning_text = StringAt(message, "reasoning_content");
  const std::string refusal = StringAt(message, "refusal");
  out.finish_raw = StringAt(choice, "finish_reason");
  out.finish = OpenAiFinish(out.finish_raw, !refusal.empty());
  if (!refusal.empty() && out.text.empty()) out.reasoning_text += refusal;
  const json usage = j.value("usage", json::object());
  out.tokens_in = IntAt(usage, {"prompt_tokens"});
  out.tokens_out = IntAt(usage, {"completion_tokens"});
  out.tokens_reasoning = IntAt(usage, {"completion_tokens_details", "reasoning_tokens"});
  out.model_reported = StringAt(j, "model");
  out.request_id = HeaderOr(http, "x-request-id");
  if (out.request_id.empty()) out.request_id = StringAt(j, "id");
  return out;
}

// Model, response id and usage of a Gemini body: reported even when it has no candidates.
Reply GeminiUsage(const json& j) {
  Reply out;
  out.model_reported = StringAt(j, "modelVersion");
  out.request_id = StringAt(j, "responseId");
  const json usage = j.value("usageMetadata", json::object());
  out.tokens_in = IntAt(usage, {"promptTokenCount"});
  out.tokens_out = IntAt(usage, {"candidatesTokenCount"});
  out.tokens_reasoning = IntAt(usage, {"thoughtsTokenCount"});
  return out;
}

FinishReason GeminiFinish(const std::string& f) {
  if (f == "STOP") return FinishReason::kStop;
  if (f == "MAX_TOKENS") return FinishReason::kLength;
  if (f == "SAFETY" || f == "PROHIBITED_CONTENT" || f == "BLOCKLIST" || f == "SPII" ||
      f == "RECITATION" || f == "IMAGE_SAFETY") {
    return FinishReason::kContentFilter;
  }
  return FinishReason::kOther;
}

Result<Reply> ParseGemini(const json& j) {
  Reply out = GeminiUsage(j);
  if (!j.contains("candidates") || !j["candidates"].is_array() || j["candidates"].empty()) {
    const json feedback = j.value("promptFeedback", json::object());
    if (feedback.contains("blockReason")) {
      out.finish = FinishReason::kContentFilter;
      out.finish_raw = "blocked:" + StringAt(feedback, "blockReason");
      return out;
    }
    return MakeError(ErrorCode::kDataLoss, "Gemini reply has no candidates and no blockReason");
  }
  const json& cand = j["candidates"][0];
  out.finish_raw = StringAt(cand, "finishReason");
  const json content = cand.value("content", json::object());
  if (content.contains("parts") && content["parts"].is_array()) {
    for (const json& part : content["parts"]) {
      if (!part.is_object()) continue;
      if (part.value("thought", false))
        out.reasoning_text += StringAt(part, "text");
      else
        out.text += StringAt(part, "text");
    }
  }
  out.finish = GeminiFinish(out.finish_raw);
  return out;
}

FinishReason AnthropicFinish(const std::string& raw) {
  if (raw == "end_turn" || raw == "stop_sequence") return FinishReason::kStop;
  if (raw == "max_tokens" || raw == "model_context_window_exceeded") return FinishReason::kLength;
  if (raw == "refusal") return FinishReason::kRefusal;
  return FinishReason::kOther;
}

Result<Reply> ParseAnthropic(const json& j, const HttpResponse& http) {
  if (!j.contains("content") || !j["content"].is_array()) {
    return MakeError(ErrorCode::kDataLoss, "Anthropic reply has no content array");
  }
  Reply out;
  for (const json& block : j["content"]) {
    if (!block.is_object()) continue;
    const std::string type = block.value("type", "");
    if (type == "text")
      out.text += StringAt(block, "text");
    else if (type == "thinking")
      out.reasoning_text += StringAt(block, "thinking");
  }
  out.finish_raw = StringAt(j, "stop_reason");
  out.finish = AnthropicFinish(out.finish_raw);
  const json usage = j.value("usage", json::object());
  out.tokens_in = IntAt(usage, {"input_tokens"}) + IntAt(usage, {"cache_read_input_tokens"}) +
                  IntAt(usage, {"cache_creation_input_tokens"});
  out.tokens_out = IntAt(usage, {"output_tokens"});
  out.model_reported = StringAt(j, "model");
  out.request_id = HeaderOr(http, "request-id");
  if (out.request_id.empty()) out.request_id = StringAt(j, "id");
  return out;
}

Result<Reply> ParseOllama(const json& j) {
  if (!j.contains("message") || !j["message"].is_object()) {
    return MakeError(ErrorCode::kDataLoss, "Ollama reply has no message object");
  }
  Reply out;
  out.text = StringAt(j["message"], "content");
  out.reasoning_text = StringAt(j["message"], "thinking");
  out.finish_raw = StringAt(j, "done_reason");
  if (out.finish_raw == "stop")
    out.finish = FinishReason::kStop;
  else if (out.finish_raw == "length")
    out.finish = FinishReason::kLength;
  else
    out.finish = FinishReason::kOther;
  out.tokens_in = IntAt(j, {"prompt_eval_count"});
  out.tokens_out = IntAt(j, {"eval_count"});
  out.model_reported = StringAt(j, "model");
  return out;
}

// Inline <think> blocks (vLLM without a reasoning parser, DeepSeek-style models) move to the
// reasoning text; the outcome follows from the finish reason and whether text is left.
Reply Normalized(Reply reply) {
  std::string stripped = StripThinkBlocks(reply.text);
  if (stripped.size() != reply.text.size()) {
    reply.reasoning_text += reply.text.substr(0, reply.text.size() - stripped.size());
  }
  reply.text = Trim(stripped);
  if (reply.finish == FinishReason::kRefusal || reply.finish == FinishReason::kContentFilter) {
    reply.outcome = CallOutcome::kRefused;
  } else if (reply.text.empty()) {
    reply.outcome =
        reply.finish == FinishReason::kLength ? CallOutcome::kBudgetExhausted : CallOutcome::kEmpty;
  } else {
    reply.outcome = CallOutcome::kAnswered;
  }
  return reply;
}

// The error message inside any vendor's error body; a short excerpt of non-JSON bodies.
std::string ErrorMessageOf(const std::string& body) {
  json j = json::parse(body, nullptr, false);
  if (j.is_array() && !j.empty()) j = j[0];
  if (j.is_object()) {
    if (j.contains("error")) {
      const json& e = j["error"];
      if (e.is_string()) return e.get<std::string>();
      if (e.is_object()) {
        std::string msg = StringAt(e, "message");
        std::string code =
            e.contains("code")
                ? (e["code"].is_string() ? e["code"].get<std::string>() : e["code"].dump())
                : StringAt(e, "type");
        if (e.contains("status") && e["status"].is_string()) code = e["status"].get<std::string>();
        return code.empty() ? msg : code + ": " + msg;
      }
    }
    if (j.contains("message")) return StringAt(j, "message");
  }
  std::string excerpt = body.substr(0, 200);
  for (char& ch : excerpt) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  return excerpt.empty() ? "(empty body)" : excerpt;
}

std::string ErrorParamOf(const std::string& body) {
  json j = json::parse(body, nullptr, false);
  if (j.is_array() && !j.empty()) j = j[0];
  if (j.is_object() && j.contains("error") && j["error"].is_object()) {
    return StringAt(j["error"], "param");
  }
  return "";
}

}  // namespace

std::string StripThinkBlocks(std::string_view text) {
  std::string out(text);
  for (;;) {
    const auto open = out.find("<think>");
    const auto close = out.find("</think>");
    if (close != std::string::npos && (open == std::string::npos || close < open)) {
      out.erase(0, close + 8);  // A reply that starts inside a think block.
      continue;
    }
    if (open == std::string::npos) break;
    if (close == std::string::npos) {
      out.erase(open);  // Unterminated: everything after it is reasoning.
      break;
    }
    out.erase(open, close + 8 - open);
  }
  return out;
}

Result<BuiltRequest> BuildRequest(const ModelConfig& model, const Conversation& conversation,
                                  std::string_view api_key,
                                  const std::map<std::string, std::string>& key_fields) {
  return Build(model, conversation, api_key, key_fields, Repairs{});
}

Result<Reply> ParseReply(const ModelConfig& model, const HttpResponse& response) {
  const json j = json::parse(response.body, nullptr, false);
  const std::string who = "reply from " + model.name;
  if (j.is_discarded() || !j.is_object()) {
    return MakeError(ErrorCode::kDataLoss, who, " (HTTP ", response.status,
                     ") is not a JSON object: ", ErrorMessageOf(response.body));
  }
  Result<Reply> parsed = MakeError(ErrorCode::kInternal, "no parser ran");
  switch (model.api) {
    case ApiKind::kOpenAiChat:
      parsed = ParseOpenAi(j, response);
      break;
    case ApiKind::kGemini:
      parsed = ParseGemini(j);
      break;
    case ApiKind::kAnthropic:
      parsed = ParseAnthropic(j, response);
      break;
    case ApiKind::kOllama:
      parsed = ParseOllama(j);
      break;
    case ApiKind::kBuiltinPrior:
      return MakeError(ErrorCode::kInvalidArgument, "builtin:prior has no replies to parse");
  }
  if (!parsed) return WithContext(parsed.error(), who);
  return Normalized(std::move(*parsed));
}

MllmClient::MllmClient(HttpTransport& transport, Clock& clock, EnvLookup env)
    : transport_(transport), clock_(clock), env_(env) {}

std::int64_t MllmClient::requests_sent() const {
  std::lock_guard lock(mutex_);
  return requests_sent_;
}

RateLimiter& MllmClient::LimiterFor(const ModelConfig& model) {
  std::lock_guard lock(mutex_);
  auto& slot = limiters_[model.name];
  if (!slot) {
    slot = std::make_unique<RateLimiter>(model.requests_per_minute,
                                         std::max(1.0, model.requests_per_minute / 60.0), clock_);
  }
  return *slot;
}

namespace {

// Counts attempts on the way through (the retry loop owns the count otherwise).
class CountingTransport final : public HttpTransport {
 public:
  CountingTransport(HttpTransport& inner, RateLimiter& limiter)
      : inner_(inner), limiter_(limiter) {}
  Result<HttpResponse> Send(const HttpRequest& request) override {
    limiter_.Acquire();
    ++count;
    return inner_.Send(request);
  }
  std::int64_t count = 0;

 private:
  HttpTransport& inner_;
  RateLimiter& limiter_;
};

// One call's fixed inputs.
struct CallPlan {
  const ModelConfig& model;
  const Conversation& conversation;
  const std::string& api_key;  // Never stored: every recorded text is redacted of it.
  const std::map<std::string, std::string>& key_fields;
};

// The record of a call before any request: its key and whom it addresses.
CallRecord NewRecord(const ModelConfig& model, const BuiltRequest& built) {
  CallRecord record;
  record.cache_key = built.cache_key;  // Of the unrepaired request: deterministic.
  record.provider = model.provider;
  record.api = std::string(ApiKindName(model.api));
  record.endpoint = built.http.url;
  record.model_requested = model.model;
  return record;
}

CallRecord WithError(CallRecord record, std::string message) {
  record.outcome = CallOutcome::kError;
  record.error = std::move(message);
  return record;
}

CallRecord WithReply(CallRecord record, const Reply& reply) {
  record.text = reply.text;
  record.reasoning_text = reply.reasoning_text;
  record.finish = reply.finish;
  record.finish_raw = reply.finish_raw;
  record.tokens_in = reply.tokens_in;
  record.tokens_out = reply.tokens_out;
  record.tokens_reasoning = reply.tokens_reasoning;
  record.model_reported = reply.model_reported;
  record.request_id = reply.request_id;
  record.outcome = reply.outcome;
  return record;
}

// A 2xx response: its reply, or an error record. Gemini reports model, id and usage even in a
// body without candidates, and the error record keeps them.
CallRecord WithParsedReply(CallRecord record, const ModelConfig& model, const HttpResponse& http) {
  Result<Reply> reply = ParseReply(model, http);
  if (reply) return WithReply(std::move(record), *reply);
  if (const json j = json::parse(http.body, nullptr, false);
      model.api == ApiKind::kGemini && j.is_object()) {
    record = WithReply(std::move(record), GeminiUsage(j));
  }
  return WithError(std::move(record), reply.error().message);
}

// The repairs after a 400 naming a parameter (drop temperature, rename the token field, ...), or
// nullopt when the error names nothing repairable.
std::optional<Repairs> RepairFor(const ModelConfig& model, const std::string& body) {
  const std::string param = ErrorParamOf(body);
  Repairs repairs;
  if (param == "temperature" ||
      (param.empty() && ErrorMessageOf(body).find("temperature") != std::string::npos)) {
    repairs.drop_temperature = true;
  } else if (param == "max_tokens" && model.api == ApiKind::kOpenAiChat) {
    repairs.token_limit_field = "max_completion_tokens";
  } else if (param == "max_completion_tokens" && model.api == ApiKind::kOpenAiChat) {
    repairs.token_limit_field = "max_tokens";
  } else if (param == "seed") {
    repairs.drop_seed = true;
  } else if (param == "reasoning_effort") {
    repairs.drop_reasoning_effort = true;
  } else {
    return std::nullopt;
  }
  return repairs;
}

std::string HttpErrorMessage(const HttpResponse& http, const std::string& url) {
  const bool quota = IsQuotaError(http.status, http.body);
  return "HTTP " + std::to_string(http.status) + " from " + url +
         (quota ? " (quota or billing: not retried)" : "") + ": " + ErrorMessageOf(http.body);
}

// Sends with retries; a 400 naming a parameter is repaired once. HTTP and transport failures
// are error records; Error only when the repaired request cannot be built.
Result<CallRecord> SendCall(const CallPlan& plan, BuiltRequest built, HttpTransport& transport,
                            Clock& clock) {
  CallRecord record = NewRecord(plan.model, built);
  RetryPolicy policy = plan.model.retry;
  policy.jitter_seed ^= std::hash<std::string>{}(record.cache_key);
  for (int repair_round = 0;; ++repair_round) {
    record.request_json = built.redacted_json;
    RetriedResponse sent = SendWithRetry(transport, built.http, policy, clock);
    record.attempts += sent.attempts;
    if (!sent.last) {
      return WithError(std::move(record), ToString(sent.last.error()));
    }
    const HttpResponse& http = *sent.last;
    record.http_status = http.status;
    record.latency_ms = http.latency.count();
    record.response_body = http.body;
    if (http.status >= 200 && http.status < 300) {
      return WithParsedReply(std::move(record), plan.model, http);
    }
    if (http.status == 400 && repair_round == 0) {
      if (std::optional<Repairs> repairs = RepairFor(plan.model, http.body)) {
        RN_ASSIGN_OR_RETURN(
            built, Build(plan.model, plan.conversation, plan.api_key, plan.key_fields, *repairs));
        continue;
      }
    }
    return WithError(std::move(record), HttpErrorMessage(http, built.http.url));
  }
}

}  // namespace

Result<CallRecord> MllmClient::Complete(const ModelConfig& model, const Conversation& conversation,
                                        const std::map<std::string, std::string>& key_fields,
                                        CallCache* cache, bool refresh) {
  RN_ASSIGN_OR_RETURN(const std::string key, ResolveApiKey(model, env_));
  RN_ASSIGN_OR_RETURN(BuiltRequest built, Build(model, conversation, key, key_fields, Repairs{}));
  if (cache != nullptr && !refresh) {
    RN_ASSIGN_OR_RETURN(std::optional<CallRecord> hit, cache->FindCall(built.cache_key));
    if (hit) {
      hit->from_cache = true;
      return *hit;
    }
  }
  CountingTransport counting(transport_, LimiterFor(model));
  const CallPlan plan{
      .model = model, .conversation = conversation, .api_key = key, .key_fields = key_fields};
  Result<CallRecord> record = SendCall(plan, std::move(built), counting, clock_);
  {
    std::lock_guard lock(mutex_);
    requests_sent_ += counting.count;
  }
  if (!record) return record;
  // A provider may echo the key (or the base_url's user:password) in any part of its answer,
  // a 200 included: no field of the record leaves the client holding it.
  return cache::RedactCall(std::move(*record), {key});
}

}  // namespace reasonnavi::reasoning
