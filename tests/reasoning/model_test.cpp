#include "reasonnavi/reasoning/model.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "test_data.hpp"

namespace reasonnavi::reasoning {
namespace {

std::optional<std::string> Env(const char* name) {
  const std::string n(name);
  if (n == "OPENAI_BASE_URL") return std::string("http://127.0.0.1:8000/v1/");
  if (n == "OLLAMA_HOST") return std::string("127.0.0.1:11434");
  if (n == "GEMINI_API_KEY") return std::string("g-key");
  return std::nullopt;
}
std::optional<std::string> NoEnv(const char*) { return std::nullopt; }

TEST(ResolveModel, ProviderSlashModelUsesTheSdkEnvironment) {
  auto openai = ResolveModel("openai/gpt-4o", {}, &Env);
  ASSERT_TRUE(openai.has_value());
  EXPECT_EQ(openai->api, ApiKind::kOpenAiChat);
  EXPECT_EQ(openai->model, "gpt-4o");
  EXPECT_EQ(openai->base_url, "http://127.0.0.1:8000/v1");
  EXPECT_EQ(openai->token_limit_field, "max_tokens");  // Self-hosted servers map only max_tokens.
  auto cloud = ResolveModel("openai/gpt-4o", {}, &NoEnv);
  EXPECT_EQ(cloud->base_url, "https://api.openai.com/v1");
  EXPECT_EQ(cloud->token_limit_field, "max_completion_tokens");
  auto ollama = ResolveModel("ollama/qwen2.5vl", {}, &Env);
  EXPECT_EQ(ollama->base_url, "http://127.0.0.1:11434");
  EXPECT_EQ(ollama->api, ApiKind::kOllama);
  EXPECT_EQ(ResolveModel("gemini/gemini-2.5-pro", {}, &NoEnv)->base_url,
            "https://generativelanguage.googleapis.com/v1beta");
  EXPECT_EQ(ResolveModel("anthropic/claude-sonnet-4-5", {}, &NoEnv)->api, ApiKind::kAnthropic);
  EXPECT_TRUE(ResolveModel("builtin:prior", {}, &NoEnv)->is_builtin());
}

TEST(ResolveModel, RejectsUnknownProvidersAndBareNames) {
  auto bad = ResolveModel("azure/gpt-4o", {}, &NoEnv);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("azure"), std::string::npos);
  EXPECT_FALSE(ResolveModel("gpt-4o", {}, &NoEnv).has_value());
  EXPECT_FALSE(ResolveModel("openai/", {}, &NoEnv).has_value());
}

TEST(ResolveApiKey, ComesFromTheEnvironmentOrA0600File) {
  auto gemini = ResolveModel("gemini/gemini-2.5-pro", {}, &Env);
  EXPECT_EQ(*ResolveApiKey(*gemini, &Env), "g-key");
  auto anthropic = ResolveModel("anthropic/claude", {}, &NoEnv);
  auto missing = ResolveApiKey(*anthropic, &NoEnv);
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message.find("ANTHROPIC_API_KEY"), std::string::npos);

  const auto dir = testing::ScratchDir("keys");
  const auto file = dir / "key";
  { std::ofstream(file) << "file-secret-123\n"; }
  ModelConfig c = *anthropic;
  c.api_key_file = file.string();
  ::chmod(file.c_str(), 0644);
  auto open = ResolveApiKey(c, &NoEnv);
  ASSERT_FALSE(open.has_value());
  EXPECT_EQ(open.error().code, ErrorCode::kPermissionDenied);
  EXPECT_EQ(open.error().message.find("file-secret-123"), std::string::npos);
  ::chmod(file.c_str(), 0600);
  EXPECT_EQ(*ResolveApiKey(c, &NoEnv), "file-secret-123");
}

TEST(LoadModelsFile, ReadsPerModelOptionsAndRejectsUnknownKeys) {
  const auto dir = testing::ScratchDir("models");
  const auto path = dir / "models.yaml";
  {
    std::ofstream out(path);
    out << "models:\n  fast:\n    spec: openai/gpt-5-mini\n    send_temperature: false\n"
           "    token_limit_field: max_completion_tokens\n    reasoning_effort: low\n"
           "    max_output_tokens: 8000\n    timeout_s: 30\n    retries: 5\n"
           "    requests_per_minute: 120\n";
  }
  auto catalog = LoadModelsFile(path, &NoEnv);
  ASSERT_TRUE(catalog.has_value()) << ToString(catalog.error());
  auto fast = ResolveModel("fast", *catalog, &NoEnv);
  ASSERT_TRUE(fast.has_value());
  EXPECT_EQ(fast->name, "fast");
  EXPECT_EQ(fast->model, "gpt-5-mini");
  EXPECT_FALSE(fast->send_temperature);
  EXPECT_EQ(fast->reasoning_effort, "low");
  EXPECT_EQ(fast->max_output_tokens, 8000);
  EXPECT_EQ(fast->timeout, std::chrono::milliseconds(30000));
  EXPECT_EQ(fast->retry.max_retries, 5);
  EXPECT_DOUBLE_EQ(fast->requests_per_minute, 120.0);

  { std::ofstream(path) << "models:\n  fast:\n    spec: openai/x\n    temprature: 0\n"; }
  auto bad = LoadModelsFile(path, &NoEnv);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("temprature"), std::string::npos);
  EXPECT_NE(bad.error().message.find("models.yaml"), std::string::npos);
  { std::ofstream(path) << "models:\n  fast:\n    spec: openai/x\n    max_output_tokens: -3\n"; }
  EXPECT_FALSE(LoadModelsFile(path, &NoEnv).has_value());
  EXPECT_EQ(LoadModelsFile(dir / "none.yaml", &NoEnv).error().code, ErrorCode::kNotFound);
}

TEST(LoadModelsFile, TheShippedExampleLoads) {
  const auto example =
      std::filesystem::path(REASONNAVI_PROMPTS_DIR).parent_path() / "models.example.yaml";
  auto catalog = LoadModelsFile(example, &Env);
  ASSERT_TRUE(catalog.has_value()) << ToString(catalog.error());
  EXPECT_EQ(catalog->size(), 5u);
  EXPECT_FALSE(catalog->at("gpt5").send_temperature);
  EXPECT_EQ(catalog->at("local-qwen").base_url, "http://127.0.0.1:8000/v1");
  EXPECT_EQ(catalog->at("qwen-ollama").num_ctx, 16384);
}

TEST(ModelConfig, TheDefaultTimeoutIsTwoMinutesPerAttemptAndBoundedInTotal) {
  auto model = ResolveModel("openai/gpt-4o", {}, &NoEnv);
  ASSERT_TRUE(model.has_value()) << ToString(model.error());
  EXPECT_EQ(model->timeout, std::chrono::seconds(120));
  EXPECT_EQ(model->connect_timeout, std::chrono::seconds(10));
  EXPECT_TRUE(Validate(*model));
  // All attempts of the default: at most 6 minutes of waiting for one call.
  EXPECT_LE(model->timeout * (model->retry.max_retries + 1), std::chrono::minutes(6));

  ModelConfig c = *model;
  c.timeout = kMinTimeout - std::chrono::milliseconds(1);
  auto low = Validate(c);
  ASSERT_FALSE(low);
  EXPECT_NE(low.error().message.find("timeout_s must be in 0.1..1800 s, got 0.099"),
            std::string::npos)
      << low.error().message;
  c.timeout = kMaxTimeout;
  c.retry.max_retries = 0;
  EXPECT_TRUE(Validate(c));
  c.retry.max_retries = 2;  // 3 x 30 min > 1 h in total.
  auto total = Validate(c);
  ASSERT_FALSE(total);
  EXPECT_NE(total.error().message.find("x attempts"), std::string::npos);
  c = *model;
  c.connect_timeout = std::chrono::milliseconds(50);
  auto connect = Validate(c);
  ASSERT_FALSE(connect);
  EXPECT_NE(connect.error().message.find("connect_timeout_s"), std::string::npos);
}

TEST(LoadModelsFile, RefusesTimeoutsThatAreNotPlausibleSeconds) {
  const auto dir = testing::ScratchDir("models_timeouts");
  const auto path = dir / "models.yaml";
  for (const char* value : {".nan", "1e300", "-5", ".inf", "0.05", "4000"}) {
    std::ofstream(path) << "models:\n  m:\n    spec: openai/x\n    timeout_s: " << value << "\n";
    auto catalog = LoadModelsFile(path, &NoEnv);
    ASSERT_FALSE(catalog.has_value()) << value;
    EXPECT_EQ(catalog.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(catalog.error().message.find("timeout_s"), std::string::npos)
        << value << ": " << catalog.error().message;
  }
  std::ofstream(path) << "models:\n  m:\n    spec: openai/x\n    timeout_s: 45.5\n";
  auto ok = LoadModelsFile(path, &NoEnv);
  ASSERT_TRUE(ok.has_value()) << ToString(ok.error());
  EXPECT_EQ(ok->at("m").timeout, std::chrono::milliseconds(45'500));
}

}  // namespace
}  // namespace reasonnavi::reasoning
