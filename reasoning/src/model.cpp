// Model specs, the models YAML file and API keys (environment or a 0600 file).
#include "reasonnavi/reasoning/model.hpp"

#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "reasonnavi/cache/redact.hpp"
#include "reasonnavi/core/text.hpp"

namespace reasonnavi::reasoning {
namespace {

std::string TrimSlash(std::string url) {
  while (!url.empty() && url.back() == '/') url.pop_back();
  return url;
}

std::string EnvOr(EnvLookup env, const char* name, const std::string& fallback) {
  if (auto value = env(name); value && !value->empty()) return *value;
  return fallback;
}

bool IsOpenAiCloud(const std::string& base_url) {
  return base_url.find("api.openai.com") != std::string::npos;
}

}  // namespace

std::string_view ApiKindName(ApiKind api) {
  switch (api) {
    case ApiKind::kOpenAiChat:
      return "openai_chat";
    case ApiKind::kGemini:
      return "gemini";
    case ApiKind::kAnthropic:
      return "anthropic";
    case ApiKind::kOllama:
      return "ollama";
    case ApiKind::kBuiltinPrior:
      return "builtin";
  }
  return "unknown";
}

std::optional<std::string> ProcessEnv(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr) return std::nullopt;
  return std::string(value);
}

namespace {

// Errors: kInvalidArgument naming the timeout, its bounds and the value given [s].
Status ValidateTimeouts(const ModelConfig& c, const std::string& where) {
  auto seconds = [](std::chrono::milliseconds ms) {
    return JsonNumber(static_cast<double>(ms.count()) / 1000.0);
  };
  if (c.timeout < kMinTimeout || c.timeout > kMaxTimeout) {
    return MakeError(ErrorCode::kInvalidArgument, where, "timeout_s must be in ",
                     seconds(kMinTimeout), "..", seconds(kMaxTimeout), " s, got ",
                     seconds(c.timeout));
  }
  if (c.connect_timeout < kMinConnectTimeout || c.connect_timeout > kMaxConnectTimeout) {
    return MakeError(ErrorCode::kInvalidArgument, where, "connect_timeout_s must be in ",
                     seconds(kMinConnectTimeout), "..", seconds(kMaxConnectTimeout), " s, got ",
                     seconds(c.connect_timeout));
  }
  const std::int64_t attempts = std::int64_t{c.retry.max_retries} + 1;
  if (c.retry.max_retries >= 0 && c.timeout.count() * attempts > kMaxTotalTimeout.count()) {
    return MakeError(ErrorCode::kInvalidArgument, where, "timeout_s x attempts (",
                     seconds(c.timeout), " s x ", attempts, ") must be at most ",
                     seconds(kMaxTotalTimeout), " s: lower timeout_s or retries");
  }
  return OkStatus();
}

}  // namespace

Status Validate(const ModelConfig& c) {
  const std::string where = "model '" + c.name + "': ";
  if (c.is_builtin()) return OkStatus();
  if (c.model.empty()) return MakeError(ErrorCode::kInvalidArgument, where, "model name is empty");
  if (c.base_url.rfind("http://", 0) != 0 && c.base_url.rfind("https://", 0) != 0) {
    return MakeError(ErrorCode::kInvalidArgument, where, "base_url '",
                     cache::RedactSecrets(c.base_url), "' must start with http:// or https://");
  }
  if (c.token_limit_field != "max_completion_tokens" && c.token_limit_field != "max_tokens") {
    return MakeError(ErrorCode::kInvalidArgument, where,
                     "token_limit_field must be "
                     "max_completion_tokens or max_tokens, got '",
                     c.token_limit_field, "'");
  }
  if (c.max_output_tokens < 1 || c.max_output_tokens > 1'000'000) {
    return MakeError(ErrorCode::kInvalidArgument, where,
                     "max_output_tokens must be in 1..1000000, got ", c.max_output_tokens);
  }
  if (!(c.temperature >= 0.0 && c.temperature <= 2.0)) {
    return MakeError(ErrorCode::kInvalidArgument, where, "temperature must be in [0, 2]");
  }
  RN_RETURN_IF_ERROR(ValidateTimeouts(c, where));
  if (c.max_response_bytes < kMinResponseBytes || c.max_response_bytes > kMaxResponseBytes) {
    return MakeError(ErrorCode::kInvalidArgument, where, "max_response_bytes must be in ",
                     kMinResponseBytes, "..", kMaxResponseBytes, ", got ", c.max_response_bytes);
  }
  if (!(c.requests_per_minute >= 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, where, "requests_per_minute must be >= 0");
  }
  if (c.num_ctx < 256)
    return MakeError(ErrorCode::kInvalidArgument, where, "num_ctx must be >= 256");
  if (c.image_detail != "high" && c.image_detail != "low" && c.image_detail != "auto") {
    return MakeError(ErrorCode::kInvalidArgument, where, "image_detail must be high, low or auto");
  }
  return Validate(c.retry);
}

Result<ModelConfig> ResolveModel(std::string_view spec, const ModelCatalog& catalog,
                                 EnvLookup env) {
  if (auto it = catalog.find(spec); it != catalog.end()) return it->second;
  ModelConfig c;
  c.name = std::string(spec);
  if (spec == "builtin:prior" || spec == "builtin/prior") {
    c.name = "builtin:prior";
    c.api = ApiKind::kBuiltinPrior;
    c.provider = "builtin";
    c.model = "prior";
    return c;
  }
  const auto slash = spec.find('/');
  if (slash == std::string_view::npos || slash == 0 || slash + 1 == spec.size()) {
    return MakeError(ErrorCode::kInvalidArgument, "model '", std::string(spec),
                     "' must be provider/model (openai/..., gemini/..., anthropic/..., "
                     "ollama/...), builtin:prior, or a name from the models file");
  }
  c.provider = std::string(spec.substr(0, slash));
  c.model = std::string(spec.substr(slash + 1));
  if (c.provider == "openai") {
    c.api = ApiKind::kOpenAiChat;
    c.base_url = TrimSlash(EnvOr(env, "OPENAI_BASE_URL", "https://api.openai.com/v1"));
    c.api_key_env = "OPENAI_API_KEY";
    // Self-hosted OpenAI-compatible servers (vLLM, Ollama, llama.cpp) map only max_tokens.
    c.token_limit_field = IsOpenAiCloud(c.base_url) ? "max_completion_tokens" : "max_tokens";
  } else if (c.provider == "gemini") {
    c.api = ApiKind::kGemini;
    c.base_url = TrimSlash(
        EnvOr(env, "GEMINI_BASE_URL", "https://generativelanguage.googleapis.com/v1beta"));
    c.api_key_env = "GEMINI_API_KEY";
  } else if (c.provider == "anthropic") {
    c.api = ApiKind::kAnthropic;
    c.base_url = TrimSlash(EnvOr(env, "ANTHROPIC_BASE_URL", "https://api.anthropic.com"));
    c.api_key_env = "ANTHROPIC_API_KEY";
  } else if (c.provider == "ollama") {
    c.api = ApiKind::kOllama;
    std::string host = EnvOr(env, "OLLAMA_HOST", "http://localhost:11434");
    if (host.rfind("http://", 0) != 0 && host.rfind("https://", 0) != 0) host = "http://" + host;
    c.base_url = TrimSlash(host);
  } else {
    return MakeError(ErrorCode::kInvalidArgument, "model '", std::string(spec),
                     "': unknown provider '", c.provider,
                     "' (known: openai, gemini, anthropic, ollama, builtin:prior)");
  }
  RN_RETURN_IF_ERROR(Validate(c));
  return c;
}

namespace {

// Only `models:` at the top. YAML::Exception propagates to LoadModelsFile.
Status CheckTopLevel(const YAML::Node& root, const std::string& where) {
  if (!root.IsMap() || !root["models"] || !root["models"].IsMap()) {
    return MakeError(ErrorCode::kInvalidArgument, where, ": expected a top-level 'models:' map");
  }
  for (const auto& top : root) {
    if (top.first.as<std::string>() != "models") {
      return MakeError(ErrorCode::kInvalidArgument, where, ": unknown top-level key '",
                       top.first.as<std::string>(), "'");
    }
  }
  return OkStatus();
}

// A `spec:` and only known keys. YAML::Exception propagates to LoadModelsFile.
Status CheckModelKeys(const YAML::Node& m, const std::string& at) {
  static const std::set<std::string> kKeys = {"spec",
                                              "base_url",
                                              "api_key_env",
                                              "api_key_file",
                                              "token_limit_field",
                                              "max_output_tokens",
                                              "temperature",
                                              "send_temperature",
                                              "reasoning_effort",
                                              "thinking_budget",
                                              "seed",
                                              "timeout_s",
                                              "connect_timeout_s",
                                              "retries",
                                              "requests_per_minute",
                                              "max_response_bytes",
                                              "num_ctx",
                                              "image_detail",
                                              "model"};
  if (!m.IsMap() || !m["spec"]) {
    return MakeError(ErrorCode::kInvalidArgument, at, ": needs a 'spec: provider/model' key");
  }
  for (const auto& kv : m) {
    if (!kKeys.count(kv.first.as<std::string>())) {
      return MakeError(ErrorCode::kInvalidArgument, at, ": unknown key '",
                       kv.first.as<std::string>(), "'");
    }
  }
  return OkStatus();
}

// A duration key [s] in 0..86400 (Validate applies the key's own bounds); NaN, infinities and
// larger values are refused here, as their cast to milliseconds would be undefined.
// Errors: kInvalidArgument naming the entry, the key and the value.
Result<std::chrono::milliseconds> Milliseconds(const YAML::Node& value, const char* name,
                                               const std::string& at) {
  const double seconds = value.as<double>();
  if (!(seconds >= 0.0 && seconds <= 86'400.0)) {
    return MakeError(ErrorCode::kInvalidArgument, at, ": ", name,
                     " must be a number of seconds in 0..86400, got ", value.as<std::string>());
  }
  return std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000));
}

// The entry's keys over the spec's defaults. Errors: kInvalidArgument (a value of the wrong type).
Result<ModelConfig> WithOverrides(ModelConfig c, const YAML::Node& m, EnvLookup env,
                                  const std::string& at) {
  auto key = [&](const char* k) { return m[k] ? std::optional<YAML::Node>(m[k]) : std::nullopt; };
  try {
    if (auto v = key("model")) c.model = v->as<std::string>();
    if (auto v = key("base_url")) c.base_url = TrimSlash(v->as<std::string>());
    if (auto v = key("api_key_env")) c.api_key_env = v->as<std::string>();
    if (auto v = key("api_key_file")) {
      c.api_key_file = v->as<std::string>();
      if (c.api_key_file.rfind("~/", 0) == 0) {
        if (auto home = env("HOME")) c.api_key_file = *home + c.api_key_file.substr(1);
      }
    }
    if (auto v = key("token_limit_field")) c.token_limit_field = v->as<std::string>();
    if (auto v = key("max_output_tokens")) c.max_output_tokens = v->as<int>();
    if (auto v = key("temperature")) c.temperature = v->as<double>();
    if (auto v = key("send_temperature")) c.send_temperature = v->as<bool>();
    if (auto v = key("reasoning_effort")) c.reasoning_effort = v->as<std::string>();
    if (auto v = key("thinking_budget")) c.thinking_budget = v->as<int>();
    if (auto v = key("seed")) c.seed = v->as<std::int64_t>();
    if (auto v = key("timeout_s")) {
      RN_ASSIGN_OR_RETURN(c.timeout, Milliseconds(*v, "timeout_s", at));
    }
    if (auto v = key("connect_timeout_s")) {
      RN_ASSIGN_OR_RETURN(c.connect_timeout, Milliseconds(*v, "connect_timeout_s", at));
    }
    if (auto v = key("retries")) c.retry.max_retries = v->as<int>();
    if (auto v = key("requests_per_minute")) c.requests_per_minute = v->as<double>();
    if (auto v = key("max_response_bytes")) c.max_response_bytes = v->as<std::int64_t>();
    if (auto v = key("num_ctx")) c.num_ctx = v->as<int>();
    if (auto v = key("image_detail")) c.image_detail = v->as<std::string>();
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, at, ": bad value: ", e.what());
  }
  return c;
}

// One entry of `models:`. YAML::Exception propagates to LoadModelsFile.
Result<ModelConfig> ModelEntry(const std::string& name, const YAML::Node& m, EnvLookup env,
                               const std::string& where) {
  const std::string at = where + ", model '" + name + "'";
  RN_RETURN_IF_ERROR(CheckModelKeys(m, at));
  auto base = ResolveModel(m["spec"].as<std::string>(), {}, env);
  if (!base) return WithContext(base.error(), at);
  ModelConfig c = *base;
  c.name = name;
  RN_ASSIGN_OR_RETURN(c, WithOverrides(std::move(c), m, env, at));
  if (Status valid = Validate(c); !valid) return WithContext(valid.error(), where);
  return c;
}

}  // namespace

Result<ModelCatalog> LoadModelsFile(const std::filesystem::path& path, EnvLookup env) {
  if (!std::filesystem::exists(path)) {
    return MakeError(ErrorCode::kNotFound, "models file ", path.string(), " does not exist");
  }
  const std::string where = "models file " + path.string();
  ModelCatalog catalog;
  try {
    const YAML::Node root = YAML::LoadFile(path.string());
    RN_RETURN_IF_ERROR(CheckTopLevel(root, where));
    for (const auto& entry : root["models"]) {
      const std::string name = entry.first.as<std::string>();
      RN_ASSIGN_OR_RETURN(ModelConfig c, ModelEntry(name, entry.second, env, where));
      catalog.emplace(name, std::move(c));
    }
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, where, ": ", e.what());
  }
  return catalog;
}

Result<std::string> ResolveApiKey(const ModelConfig& c, EnvLookup env) {
  if (c.is_builtin()) return std::string();
  if (!c.api_key_file.empty()) {
    struct stat st {};
    if (::stat(c.api_key_file.c_str(), &st) != 0) {
      return MakeError(ErrorCode::kNotFound, "model '", c.name, "': api_key_file ", c.api_key_file,
                       " does not exist");
    }
    if ((st.st_mode & 077) != 0) {
      return MakeError(ErrorCode::kPermissionDenied, "model '", c.name, "': api_key_file ",
                       c.api_key_file, " must not be readable by group or others (chmod 600)");
    }
    std::ifstream in(c.api_key_file);
    std::stringstream text;
    text << in.rdbuf();
    std::string key = text.str();
    while (!key.empty() && (key.back() == '\n' || key.back() == '\r' || key.back() == ' ')) {
      key.pop_back();
    }
    if (key.empty()) {
      return MakeError(ErrorCode::kInvalidArgument, "model '", c.name, "': api_key_file ",
                       c.api_key_file, " is empty");
    }
    return key;
  }
  if (c.api_key_env.empty()) return std::string();
  if (auto value = env(c.api_key_env.c_str()); value && !value->empty()) return *value;
  if (c.api == ApiKind::kGemini) {
    if (auto value = env("GOOGLE_API_KEY"); value && !value->empty()) return *value;
  }
  // A self-hosted OpenAI-compatible server usually needs no key.
  if (c.api == ApiKind::kOpenAiChat && !IsOpenAiCloud(c.base_url)) return std::string();
  return MakeError(ErrorCode::kNotFound, "model '", c.name, "': environment variable ",
                   c.api_key_env, " is not set");
}

}  // namespace reasonnavi::reasoning
