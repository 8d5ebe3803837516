// replies.hpp: OpenAI-shaped replies and a request classifier for scripted loopback servers.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "loopback_server.hpp"

namespace reasonnavi::testing {

inline std::string OpenAiText(const std::string& content, const std::string& finish = "stop") {
  return nlohmann::json{{"id", "chatcmpl-x"},
                        {"model", "served-model"},
                        {"choices",
                         {{{"index", 0},
                           {"message", {{"role", "assistant"}, {"content", content}}},
                           {"finish_reason", finish}}}},
                        {"usage", {{"prompt_tokens", 1000}, {"completion_tokens", 20}}}}
      .dump();
}

enum class Stage { kRoom, kNode, kSingle, kDirect, kJudge, kUnknown };

// clang-tidy 14 flags the implicit members through nlohmann::json's; a throw there ends the
// test, which is what a test wants.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct ParsedRequest {
  Stage stage = Stage::kUnknown;
  std::string model;
  int images = 0;    // In the first user message.
  int messages = 0;  // Including system.
  std::string first_text;
  nlohmann::json body;
};

inline ParsedRequest Classify(const RecordedRequest& req) {
  ParsedRequest p;
  p.body = nlohmann::json::parse(req.body, nullptr, false);
  if (!p.body.is_object()) return p;
  p.model = p.body.value("model", "");
  const auto& messages = p.body["messages"];
  p.messages = static_cast<int>(messages.size());
  for (const auto& m : messages) {
    if (m["role"] != "user" || !m["content"].is_array()) continue;
    for (const auto& part : m["content"]) {
      if (part["type"] == "image_url") ++p.images;
      if (part["type"] == "text") p.first_text = part["text"];
    }
    break;
  }
  const std::string& t = p.first_text;
  if (t.find("Two planners proposed") != std::string::npos)
    p.stage = Stage::kJudge;
  else if (t.find("Each room is outlined") != std::string::npos)
    p.stage = Stage::kRoom;
  else if (t.find("numbered navigation nodes (the places") != std::string::npos)
    p.stage = Stage::kNode;
  else if (t.find("Node numbers restart") != std::string::npos)
    p.stage = Stage::kSingle;
  else if (t.find("pixels wide") != std::string::npos)
    p.stage = Stage::kDirect;
  return p;
}

}  // namespace reasonnavi::testing
