// reasonnavi/reasoning/model.hpp
//
// Which MLLM to call and how: a model spec `provider/model` (openai/gpt-4o, gemini/...,
// anthropic/..., ollama/...; `builtin:prior` is the network-free baseline) resolved against the
// SDKs' environment variables (OPENAI_BASE_URL, OPENAI_API_KEY, ANTHROPIC_BASE_URL,
// ANTHROPIC_API_KEY, GEMINI_API_KEY, GEMINI_BASE_URL, OLLAMA_HOST), optionally overridden by a
// models YAML file naming models with per-model options. Per-endpoint quirks (token-limit field,
// whether temperature may be sent, the reasoning knob) are configuration, never inferred.
//
// Models file:
//   models:
//     fast:                         # used as --model fast
//       spec: openai/gpt-4o-mini    # provider/model
//       base_url: http://127.0.0.1:8000/v1
//       api_key_env: VLLM_KEY       # or api_key_file: /home/me/.vllm_key (mode 0600)
//       token_limit_field: max_tokens
//       max_output_tokens: 4096
//       temperature: 0              # or send_temperature: false
//       reasoning_effort: low
//       thinking_budget: 1024
//       seed: 1234
//       timeout_s: 120
//       connect_timeout_s: 10
//       retries: 4
//       requests_per_minute: 60
//       num_ctx: 8192               # ollama native only
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/reasoning/retry.hpp"

namespace reasonnavi::reasoning {

enum class ApiKind {
  kOpenAiChat,  // POST {base}/chat/completions (OpenAI, vLLM, Ollama, llama.cpp, SGLang, LM Studio)
  kGemini,      // POST {base}/models/{model}:generateContent
  kAnthropic,   // POST {base}/v1/messages
  kOllama,      // POST {host}/api/chat (native)
  kBuiltinPrior,  // No network: the embedded baseline.
};

std::string_view ApiKindName(
    ApiKind api);  // "openai_chat", "gemini", "anthropic", "ollama", "builtin"

// Bounds of ModelConfig::max_response_bytes [bytes]: 8 MiB by default, 1 KiB to 256 MiB.
inline constexpr std::int64_t kDefaultMaxResponseBytes = std::int64_t{8} << 20;
inline constexpr std::int64_t kMinResponseBytes = std::int64_t{1} << 10;
inline constexpr std::int64_t kMaxResponseBytes = std::int64_t{256} << 20;

// Bounds of ModelConfig::timeout (one attempt, connect to last byte): 120 s by default, 0.1 s to
// 30 min (a slow local model on a long prompt). connect_timeout: 10 s, 100 ms to 5 min. All
// attempts together (timeout x (retry.max_retries + 1)) may take at most kMaxTotalTimeout.
inline constexpr std::chrono::milliseconds kDefaultTimeout{120'000};
inline constexpr std::chrono::milliseconds kMinTimeout{100};
inline constexpr std::chrono::milliseconds kMaxTimeout{1'800'000};
inline constexpr std::chrono::milliseconds kDefaultConnectTimeout{10'000};
inline constexpr std::chrono::milliseconds kMinConnectTimeout{100};
inline constexpr std::chrono::milliseconds kMaxConnectTimeout{300'000};
inline constexpr std::chrono::milliseconds kMaxTotalTimeout{3'600'000};

struct ModelConfig {
  std::string name;  // What the user wrote (spec or models-file name); names the reasoner.
  ApiKind api = ApiKind::kOpenAiChat;
  std::string provider;      // "openai", "gemini", "anthropic", "ollama", "builtin".
  std::string model;         // Exact model string sent to the server.
  std::string base_url;      // No trailing slash. OpenAI: includes /v1.
  std::string api_key_env;   // Environment variable holding the key ("" = none needed).
  std::string api_key_file;  // Alternative: a file with mode 0600 holding the key.
  std::string token_limit_field = "max_completion_tokens";  // OpenAI chat only.
  int max_output_tokens = 4096;
  bool send_temperature = true;
  double temperature = 0.0;
  std::optional<std::int64_t> seed;
  std::string reasoning_effort;        // OpenAI reasoning_effort / Anthropic effort / Ollama think.
  std::optional<int> thinking_budget;  // Gemini thinkingBudget / Anthropic budget_tokens.
  std::string image_detail = "high";   // OpenAI image detail.
  int num_ctx = 8192;                  // Ollama native context length.
  std::chrono::milliseconds timeout = kDefaultTimeout;  // Per attempt.
  std::chrono::milliseconds connect_timeout = kDefaultConnectTimeout;
  RetryPolicy retry;
  double requests_per_minute = 0.0;  // 0: unlimited.
  // Larger replies are refused while they arrive (kResourceExhausted, not retried): a model's
  // answer is kilobytes, and every byte is stored in the bundle.
  std::int64_t max_response_bytes = kDefaultMaxResponseBytes;

  bool is_builtin() const { return api == ApiKind::kBuiltinPrior; }
};

// Errors: kInvalidArgument naming the field and model (max_response_bytes outside
// kMinResponseBytes..kMaxResponseBytes, timeout or connect_timeout outside their bounds, and
// all attempts' timeouts together over kMaxTotalTimeout among them).
Status Validate(const ModelConfig& config);

using ModelCatalog = std::map<std::string, ModelConfig, std::less<>>;

// Reads the environment through this seam (tests pass their own map).
using EnvLookup = std::optional<std::string> (*)(const char* name);
std::optional<std::string> ProcessEnv(const char* name);

// Resolves `spec`: a catalog name first, then `provider/model` with the environment's base URLs,
// then `builtin:prior`. Errors: kInvalidArgument (unknown provider, empty model, bad URL).
Result<ModelConfig> ResolveModel(std::string_view spec, const ModelCatalog& catalog = {},
                                 EnvLookup env = &ProcessEnv);

// Parses a models YAML file (format above). Unknown keys are rejected.
// Errors: kNotFound (missing file), kInvalidArgument (naming file, model and key).
Result<ModelCatalog> LoadModelsFile(const std::filesystem::path& path, EnvLookup env = &ProcessEnv);

// The API key for `config`: from api_key_file (must be mode 0600 or stricter) or api_key_env.
// An empty string when the endpoint needs none (ollama, a local OpenAI-compatible base URL).
// Errors: kPermissionDenied (file readable by group/others), kNotFound (variable unset for a
// provider that needs a key), kInvalidArgument. Messages name the variable or file, never the key.
Result<std::string> ResolveApiKey(const ModelConfig& config, EnvLookup env = &ProcessEnv);

}  // namespace reasonnavi::reasoning
