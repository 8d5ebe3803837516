// reasonnavi/reasoning/batch.hpp
//
// Reasoning about many goals: `--jobs` workers decide goals concurrently (each MLLM still obeys
// its own request-rate limit), every finished decision is stored at once (goal, decision and its
// calls in one transaction), so a killed batch resumes where it stopped. A goal whose decision
// key already has an ok decision is skipped without any HTTP request unless `refresh` is set.
// Failed decisions are recorded but never served as cache hits.
//
// Example:
//   RN_ASSIGN_OR_RETURN(BatchReport report,
//                       ReasonBatch(goals, site, hash, {.reason = config, .jobs = 8}, client,
//                       store));
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/progress.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/reasoning/chat.hpp"
#include "reasonnavi/reasoning/reasoner.hpp"

namespace reasonnavi::reasoning {

// Where decisions persist (the bundle: see bundle_store.hpp). Implementations must be safe to
// call from several threads (the batch serialises nothing itself).
class DecisionStore : public CallCache {
 public:
  // True if an ok decision with this key exists.
  virtual Result<bool> HasDecision(const std::string& decision_key) = 0;
  // Stores goal + decision + every call in one transaction; calls with outcome kError are stored
  // as calls (for the record) but never returned by FindCall.
  virtual Status SaveDecision(const Decision& decision) = 0;
};

struct BatchConfig {
  ReasonConfig reason;
  int jobs = 1;  // Concurrent goals, 1..64.
};

// Errors: kInvalidArgument naming the field.
Status Validate(const BatchConfig& config);

struct BatchReport {
  int goals = 0;
  int decided = 0;         // New ok decisions.
  int cached = 0;          // Skipped: an ok decision existed.
  int failed = 0;          // Recorded failures.
  std::int64_t calls = 0;  // Calls made or served from the call cache for new decisions.
  std::int64_t cached_calls = 0;
  std::int64_t tokens_in = 0;
  std::int64_t tokens_out = 0;
  int discriminator_used = 0;
  int agreed = 0;
  std::vector<std::string> failures;  // "goal: why".
};

// Errors: only configuration/store errors (kInvalidArgument, kFailedPrecondition, kUnavailable,
// key errors); a goal that cannot be decided is a recorded failure in the report.
Result<BatchReport> ReasonBatch(const std::vector<GoalSpec>& goals, const SiteMap& site,
                                std::string_view map_hash, const BatchConfig& config,
                                MllmClient& client, DecisionStore& store,
                                Progress* progress = nullptr);

// Limits of the goal files a user passes [bytes, pixels].
inline constexpr std::uintmax_t kMaxGoalsFileBytes = 1u << 20;
inline constexpr std::uintmax_t kMaxGoalImageBytes = 20u << 20;
inline constexpr std::int64_t kMaxGoalImagePixels = std::int64_t{4096} * 4096;

// Reads a goals file: one goal per line; "text: ..." for a text goal, "image: path [category]"
// for an image goal (path relative to the file, read by LoadGoalImage), anything else an object
// category. Blank lines and lines starting with '#' are skipped.
// Errors: kNotFound; kInvalidArgument (not a regular file, e.g. /dev/zero; a bad line, as
// file:line); kResourceExhausted (larger than kMaxGoalsFileBytes); LoadGoalImage's, as file:line.
Result<std::vector<GoalSpec>> LoadGoalsFile(const std::string& path);

// A goal image as sent to the models: a regular file of at most kMaxGoalImageBytes that decodes
// as an image of at most kMaxGoalImagePixels. PNG and JPEG bytes are kept as they are; PNM and
// BMP are re-encoded as PNG.
// Errors: kNotFound; kInvalidArgument (not a regular file, not an image, truncated);
//         kResourceExhausted (too many bytes or pixels). Messages name the path.
Result<EncodedImage> LoadGoalImage(const std::filesystem::path& path);

}  // namespace reasonnavi::reasoning
