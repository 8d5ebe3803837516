// Answer-line parsing: tolerant of case, markdown and punctuation, never guessing.
#include "reasonnavi/reasoning/answer.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>

namespace reasonnavi::reasoning {
namespace {

std::vector<std::string> Lines(std::string_view text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in{std::string(text)};
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

std::string Normalize(std::string_view line) {
  std::string out;
  for (char ch : line) {
    if (ch == '*' || ch == '`' || ch == '_' || ch == '\r') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  }
  const auto start = out.find_first_not_of(" \t-+>#");
  if (start == std::string::npos) return "";
  out.erase(0, start);
  while (!out.empty() && std::isspace(static_cast<unsigned char>(out.back()))) out.pop_back();
  return out;
}

// Every number that follows `keyword` (after spaces, ':', '#', '=', "no.", "number").
std::vector<long> NumbersAfter(const std::string& line, std::string_view keyword) {
  std::vector<long> out;
  for (auto pos = line.find(keyword); pos != std::string::npos; pos = line.find(keyword, pos + 1)) {
    // Whole word only: "bedroom 3" must not read as "room 3".
    if (pos > 0 && std::isalpha(static_cast<unsigned char>(line[pos - 1]))) continue;
    std::size_t i = pos + keyword.size();
    if (i < line.size() && line[i] == 's') ++i;  // "rooms", "nodes"
    for (;;) {
      while (i < line.size() && (line[i] == ' ' || line[i] == ':' || line[i] == '#' ||
                                 line[i] == '=' || line[i] == '(' || line[i] == '[')) {
        ++i;
      }
      if (line.compare(i, 3, "no.") == 0) {
        i += 3;
        continue;
      }
      if (line.compare(i, 6, "number") == 0) {
        i += 6;
        continue;
      }
      break;
    }
    const bool negative = i + 1 < line.size() && line[i] == '-';
    if (negative) ++i;
    if (i >= line.size() || std::isdigit(static_cast<unsigned char>(line[i])) == 0) continue;
    char* end = nullptr;
    const long value = std::strtol(line.c_str() + i, &end, 10);
    // "Room 2.7" names no room: a fraction is not read as its integer part ("Room 2." is 2).
    const std::size_t after = static_cast<std::size_t>(end - line.c_str());
    if (after + 1 < line.size() && line[after] == '.' &&
        std::isdigit(static_cast<unsigned char>(line[after + 1])) != 0) {
      continue;
    }
    out.push_back(negative ? -value : value);
  }
  return out;
}

std::string KeywordLabel(std::string_view keyword) {
  if (keyword == "model") return "Decision: Model N";
  std::string label(keyword);
  if (keyword == "room") label = "Room";
  return label + " N";
}

}  // namespace

std::string NormalizedLastLine(std::string_view text) {
  const auto lines = Lines(text);
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    std::string n = Normalize(*it);
    if (!n.empty()) return n;
  }
  return "";
}

Result<NumberedAnswer> ParseNumberedAnswer(std::string_view text, std::string_view keyword,
                                           int max_value) {
  const std::string last = NormalizedLastLine(text);
  if (last.empty()) return MakeError(ErrorCode::kInvalidArgument, "the reply was empty");
  const auto numbers = NumbersAfter(last, keyword);
  if (numbers.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "the last line \"", last.substr(0, 120),
                     "\" is not of the form \"", KeywordLabel(keyword), "\"");
  }
  const long value = numbers.front();
  if (value < 1 || value > max_value) {
    return MakeError(ErrorCode::kNotFound, std::string(keyword), " ", std::to_string(value),
                     " does not exist; valid numbers are 1 to ", std::to_string(max_value));
  }
  NumberedAnswer out{.value = static_cast<int>(value)};
  for (const std::string& raw : Lines(text)) {
    const std::string line = Normalize(raw);
    if (line.rfind("alternative", 0) != 0 && line.rfind("fall-back", 0) != 0 &&
        line.rfind("fallback", 0) != 0) {
      continue;
    }
    for (long alt : NumbersAfter(line, keyword)) {
      const int a = static_cast<int>(alt);
      if (alt >= 1 && alt <= max_value && a != out.value &&
          std::find(out.alternatives.begin(), out.alternatives.end(), a) ==
              out.alternatives.end()) {
        out.alternatives.push_back(a);
      }
    }
  }
  return out;
}

Result<RoomNodeAnswer> ParseRoomNodeAnswer(std::string_view text, int room_count,
                                           const std::vector<int>& nodes_per_room) {
  const std::string last = NormalizedLastLine(text);
  const auto rooms = NumbersAfter(last, "room");
  const auto nodes = NumbersAfter(last, "node");
  if (rooms.empty() || nodes.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "the last line \"", last.substr(0, 120),
                     "\" is not of the form \"Room R, node X\"");
  }
  const RoomNodeAnswer out{.room = static_cast<int>(rooms.front()),
                           .node = static_cast<int>(nodes.front())};
  if (rooms.front() < 1 || rooms.front() > room_count) {
    return MakeError(ErrorCode::kNotFound, "room ", std::to_string(rooms.front()),
                     " does not exist; valid rooms are 1 to ", std::to_string(room_count));
  }
  const int count = nodes_per_room[static_cast<std::size_t>(out.room - 1)];
  if (nodes.front() < 1 || nodes.front() > count) {
    return MakeError(ErrorCode::kNotFound, "room ", std::to_string(out.room), " has nodes 1 to ",
                     std::to_string(count), ", not node ", std::to_string(nodes.front()));
  }
  return out;
}

Result<PointAnswer> ParsePointAnswer(std::string_view text, int width, int height) {
  const std::string last = NormalizedLastLine(text);
  auto pos = last.find("point");
  pos = last.find('(', pos == std::string::npos ? 0 : pos);
  if (pos == std::string::npos) {
    return MakeError(ErrorCode::kInvalidArgument, "the last line \"", last.substr(0, 120),
                     "\" is not of the form \"Point: (u, v)\"");
  }
  char* end = nullptr;
  const char* start = last.c_str() + pos + 1;
  const double u = std::strtod(start, &end);
  if (end == start) return MakeError(ErrorCode::kInvalidArgument, "no u coordinate after \"(\"");
  while (*end == ' ' || *end == ',' || *end == ';') ++end;
  const char* vstart = end;
  const double v = std::strtod(vstart, &end);
  if (end == vstart) return MakeError(ErrorCode::kInvalidArgument, "no v coordinate in \"(u, v)\"");
  if (!(u >= 0 && u < width && v >= 0 && v < height)) {
    return MakeError(ErrorCode::kNotFound, "point (", std::to_string(static_cast<long>(u)), ", ",
                     std::to_string(static_cast<long>(v)), ") is outside the ",
                     std::to_string(width), " x ", std::to_string(height), " image");
  }
  return PointAnswer{.u = u, .v = v};
}

}  // namespace reasonnavi::reasoning
