// libFuzzer target: the MLLM answer parsers (numbered, room+node, point answers). The first
// byte picks the bounds the parsers check against; the rest is the model's reply.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "reasonnavi/reasoning/answer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int bound = data[0] % 16;  // 0 included: no valid value at all.
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  namespace r = reasonnavi::reasoning;
  (void)r::ParseNumberedAnswer(text, "room", bound);
  (void)r::ParseNumberedAnswer(text, "node", bound);
  (void)r::ParseNumberedAnswer(text, "model", bound);
  const std::vector<int> nodes_per_room(static_cast<std::size_t>(bound), bound / 2);
  (void)r::ParseRoomNodeAnswer(text, bound, nodes_per_room);
  (void)r::ParsePointAnswer(text, bound * 64, bound * 48);
  (void)r::NormalizedLastLine(text);
  return 0;
}
