// libFuzzer target: the review API's JSON request bodies, parsed as the server parses them and
// handed to every edit endpoint. The bundle does not exist, so each body is checked in full and
// a valid one ends at the bundle open; the oracle is that every answer is an error status with
// a JSON body (an edit can never be acknowledged here).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string_view>

#include "fuzz_support.hpp"
#include "review_api.hpp"

namespace {

void CheckAnswer(const reasonnavi::review::internal::ApiResponse& response) {
  const auto body = nlohmann::json::parse(response.body, nullptr, /*allow_exceptions=*/false);
  if (response.status < 400 || !body.is_object() || !body.contains("error")) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static reasonnavi::review::internal::ReviewApi api(reasonnavi::fuzz::ScratchDir() / "missing.db");
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json body = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (body.is_discarded() || !body.is_object()) return 0;  // The server answers 400 itself.
  CheckAnswer(api.PostVerdict(1, body));
  CheckAnswer(api.PostOverride(1, body));
  CheckAnswer(api.PostRoomEdit(0, 1, body));
  CheckAnswer(api.PostMerge(0, body));
  CheckAnswer(api.PostNote(body));
  return 0;
}
