// The executor flags that `navigate` and `eval --agent reasonnavi` share (--paper-mode,
// --category-fallback, --segmenter), registered with one help text each.
//
// Example:
//   ExecutorFlags flags;
//   AddExecutorFlags(*sub, flags, "");
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace reasonnavi::cli {

struct ExecutorFlags {
  bool paper_mode = false;         // No next-candidate fall-back after a failed verification.
  bool category_fallback = false;  // cached: a text/image goal may get its category's decision.
  std::string segmenter = "gt";    // executor::ParseMaskSource: gt or depth.
};

// `prefix` starts every help text (eval: "reasonnavi agent: ").
void AddExecutorFlags(CLI::App& app, ExecutorFlags& flags, const std::string& prefix);

}  // namespace reasonnavi::cli
