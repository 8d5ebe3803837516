// reasonnavi/reasoning/answer.hpp
//
// Reading the answer off an MLLM's final text: the last non-empty line gives `Room X`, `node X`,
// `Decision: Model N` or `Point: (u, v)`; case, markdown (**, `, #, >), list bullets and
// punctuation are tolerated. An optional earlier line `Alternatives: Room 4, Room 2` gives the
// ranked fall-backs. Nothing is guessed: an answer that cannot be read or is out of range is
// reported as such, and the caller asks again (bounded) or records a failure.
//
// Example:
//   ParsedAnswer a = ParseNumberedAnswer("I think...\n**Room 3.**", "room", 5);  // a.value = 3
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace reasonnavi::reasoning {

enum class AnswerStatus { kOk, kUnparseable, kOutOfRange };

struct ParsedAnswer {
  AnswerStatus status = AnswerStatus::kUnparseable;
  int value = 0;                  // The chosen number (1-based as shown), when kOk.
  std::vector<int> alternatives;  // Ranked, in range, without `value`, no duplicates.
  std::string problem;            // Why it failed, for the corrective follow-up.
};

// `keyword` is "room", "node" or "model" (the last matches `Decision: Model N`). Valid values are
// 1..max_value.
ParsedAnswer ParseNumberedAnswer(std::string_view text, std::string_view keyword, int max_value);

// Single-stage answers: last line `Room R, node N` (both 1-based).
struct RoomNodeAnswer {
  AnswerStatus status = AnswerStatus::kUnparseable;
  int room = 0;
  int node = 0;
  std::string problem;
};
// `nodes_in_room(room)` gives the node count of a 1-based room (0 if none).
RoomNodeAnswer ParseRoomNodeAnswer(std::string_view text, int room_count,
                                   const std::vector<int>& nodes_per_room);

// Direct coordinates: last line `Point: (u, v)` in image pixels, within width x height.
struct PointAnswer {
  AnswerStatus status = AnswerStatus::kUnparseable;
  double u = 0.0;
  double v = 0.0;
  std::string problem;
};
PointAnswer ParsePointAnswer(std::string_view text, int width, int height);

// The last non-empty line with markdown decoration removed, lower-cased.
std::string NormalizedLastLine(std::string_view text);

}  // namespace reasonnavi::reasoning
