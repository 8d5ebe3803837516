// reasonnavi/reasoning/prompts.hpp
//
// The project's prompt templates (reasoning/prompts/*.txt), embedded into the binary at build
// time. Each file starts with a `version: N` line; `{{name}}` placeholders are filled by
// RenderPrompt. A template's id "name@N" joins every cache key, so editing a prompt and bumping
// its version never serves a stale decision.
//
// Example:
//   Result<PromptTemplate> t = GetPrompt("stage1_room");
//   Result<std::string> text = RenderPrompt(*t, {{"goal", "a bed"}, {"room_count", "5"}});
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::reasoning {

struct PromptTemplate {
  std::string name;  // File stem, e.g. "stage1_room".
  int version = 0;
  std::string body;  // Text after the version line.

  std::string id() const { return name + "@" + std::to_string(version); }
};

// Names: system, goal_object, goal_text, goal_image, stage1_room, stage2_node, single_stage,
// direct_coords, discriminator, corrective.
// Errors: kNotFound for an unknown name.
Result<PromptTemplate> GetPrompt(std::string_view name);
std::vector<std::string> PromptNames();

// Parses a template file's text. Errors: kInvalidArgument (missing/bad version line).
Result<PromptTemplate> ParsePromptTemplate(std::string name, std::string_view text);

// Replaces every {{key}}. Errors: kInvalidArgument naming a placeholder without a value.
Result<std::string> RenderPrompt(const PromptTemplate& prompt,
                                 const std::map<std::string, std::string>& values);

}  // namespace reasonnavi::reasoning
