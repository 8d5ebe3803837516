// reasonnavi/reasoning/answer.hpp
//
// Reading the answer off an MLLM's final text: the last non-empty line gives `Room X`, `node X`,
// `Decision: Model N` or `Point: (u, v)`; case, markdown (**, `, #, >), list bullets and
// punctuation are tolerated. An optional earlier line `Alternatives: Room 4, Room 2` gives the
// ranked fall-backs. Nothing is guessed: an answer that cannot be read, or that names nothing
// that exists, is an Error whose message says the problem in words; the caller asks again
// (bounded) with that message in the corrective follow-up, so it is part of the next request.
//
// Example:
//   Result<NumberedAnswer> a = ParseNumberedAnswer("I think...\n**Room 3.**", "room", 5);
//   // a->value == 3
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::reasoning {

struct NumberedAnswer {
  int value = 0;                  // The chosen number (1-based as shown).
  std::vector<int> alternatives;  // Ranked, in range, without `value`, no duplicates.
};

// `keyword` is "room", "node" or "model" (the last matches `Decision: Model N`). Valid values are
// 1..max_value.
// Errors: kInvalidArgument (empty reply, or the last line is not `<Keyword> N`);
//         kNotFound (N is outside 1..max_value).
Result<NumberedAnswer> ParseNumberedAnswer(std::string_view text, std::string_view keyword,
                                           int max_value);

// Single-stage answers: last line `Room R, node N` (both 1-based).
struct RoomNodeAnswer {
  int room = 0;
  int node = 0;
};
// `nodes_per_room[r - 1]` is the node count of 1-based room r (0 if none).
// Errors: kInvalidArgument (the last line is not `Room R, node N`);
//         kNotFound (no such room, or no such node in that room).
Result<RoomNodeAnswer> ParseRoomNodeAnswer(std::string_view text, int room_count,
                                           const std::vector<int>& nodes_per_room);

// Direct coordinates: last line `Point: (u, v)` in image pixels, within width x height.
struct PointAnswer {
  double u = 0.0;
  double v = 0.0;
};
// Errors: kInvalidArgument (no `(u, v)` pair on the last line); kNotFound (outside the image).
Result<PointAnswer> ParsePointAnswer(std::string_view text, int width, int height);

// The last non-empty line with markdown decoration removed, lower-cased.
std::string NormalizedLastLine(std::string_view text);

}  // namespace reasonnavi::reasoning
