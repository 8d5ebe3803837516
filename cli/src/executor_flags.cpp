#include "executor_flags.hpp"

#include <cctype>

namespace reasonnavi::cli {

void AddExecutorFlags(CLI::App& app, ExecutorFlags& flags, const std::string& prefix) {
  // A help text as navigate shows it, or after eval's prefix with a lower-case first letter.
  auto help = [&prefix](std::string text) {
    if (!prefix.empty()) text[0] = static_cast<char>(std::tolower(text[0]));
    return prefix + text;
  };
  app.add_flag("--paper-mode", flags.paper_mode,
               help("Stop after a failed verification (no next-candidate fall-back)"));
  app.add_flag("--category-fallback", flags.category_fallback,
               help("cached: a text or image goal without a decision of its own gets its "
                    "category's decision (default: it fails with an error naming the goal)"));
  app.add_option("--segmenter", flags.segmenter,
                 help("Detection masks: gt (the simulator's; depth fills missing ones) or depth "
                      "(the depth-mode segmenter for all)"))
      ->default_val("gt");
}

}  // namespace reasonnavi::cli
