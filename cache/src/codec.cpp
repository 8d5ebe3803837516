#include "codec.hpp"

#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace reasonnavi::cache::codec {
namespace {

void PutU32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

void PutF64(std::vector<std::uint8_t>& out, double value) {
  const auto bits = std::bit_cast<std::uint64_t>(value);
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool U32(std::uint32_t& value) {
    if (bytes_.size() - pos_ < 4) return false;
    value = 0;
    for (int i = 0; i < 4; ++i)
      value |= static_cast<std::uint32_t>(bytes_[pos_ + static_cast<std::size_t>(i)]) << (8 * i);
    pos_ += 4;
    return true;
  }
  bool F64(double& value) {
    if (bytes_.size() - pos_ < 8) return false;
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i)
      bits |= static_cast<std::uint64_t>(bytes_[pos_ + static_cast<std::size_t>(i)]) << (8 * i);
    value = std::bit_cast<double>(bits);
    pos_ += 8;
    return true;
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

void PutRing(std::vector<std::uint8_t>& out, const Polygon2& ring) {
  PutU32(out, static_cast<std::uint32_t>(ring.vertices.size()));
  for (const Point2& p : ring.vertices) {
    PutF64(out, p.x);
    PutF64(out, p.y);
  }
}

bool GetRing(Reader& reader, Polygon2& ring) {
  std::uint32_t count = 0;
  if (!reader.U32(count)) return false;
  if (reader.remaining() / 16 < count) return false;
  ring.vertices.resize(count);
  for (Point2& p : ring.vertices) {
    if (!reader.F64(p.x) || !reader.F64(p.y)) return false;
  }
  return true;
}

}  // namespace

std::vector<std::uint8_t> EncodePolygon(const PolygonWithHoles2& polygon) {
  std::vector<std::uint8_t> out;
  std::size_t vertices = polygon.outer.vertices.size();
  for (const Polygon2& hole : polygon.holes) vertices += hole.vertices.size();
  out.reserve(4 + 4 * (1 + polygon.holes.size()) + 16 * vertices);
  PutU32(out, static_cast<std::uint32_t>(1 + polygon.holes.size()));
  PutRing(out, polygon.outer);
  for (const Polygon2& hole : polygon.holes) PutRing(out, hole);
  return out;
}

Result<PolygonWithHoles2> DecodePolygon(std::span<const std::uint8_t> bytes) {
  Reader reader(bytes);
  std::uint32_t rings = 0;
  if (!reader.U32(rings) || rings == 0 || reader.remaining() / 4 < rings) {
    return MakeError(ErrorCode::kDataLoss, "polygon blob: bad ring count");
  }
  PolygonWithHoles2 polygon;
  if (!GetRing(reader, polygon.outer)) {
    return MakeError(ErrorCode::kDataLoss, "polygon blob: truncated outer ring");
  }
  polygon.holes.resize(rings - 1);
  for (Polygon2& hole : polygon.holes) {
    if (!GetRing(reader, hole))
      return MakeError(ErrorCode::kDataLoss, "polygon blob: truncated hole");
  }
  if (reader.remaining() != 0)
    return MakeError(ErrorCode::kDataLoss, "polygon blob: trailing bytes");
  return polygon;
}

std::vector<std::uint8_t> EncodeSegments(const std::vector<Segment2>& segments) {
  std::vector<std::uint8_t> out;
  out.reserve(32 * segments.size());
  for (const Segment2& s : segments) {
    PutF64(out, s.a.x);
    PutF64(out, s.a.y);
    PutF64(out, s.b.x);
    PutF64(out, s.b.y);
  }
  return out;
}

Result<std::vector<Segment2>> DecodeSegments(std::span<const std::uint8_t> bytes) {
  if (bytes.size() % 32 != 0)
    return MakeError(ErrorCode::kDataLoss, "segments blob: size ", bytes.size());
  Reader reader(bytes);
  std::vector<Segment2> segments(bytes.size() / 32);
  for (Segment2& s : segments) {
    reader.F64(s.a.x);
    reader.F64(s.a.y);
    reader.F64(s.b.x);
    reader.F64(s.b.y);
  }
  return segments;
}

std::vector<std::uint8_t> EncodeInt32s(const std::vector<std::int32_t>& values) {
  if constexpr (std::endian::native == std::endian::little) {
    // The blob is the little-endian array itself (room labels: millions of values).
    std::vector<std::uint8_t> out(4 * values.size());
    if (!values.empty()) std::memcpy(out.data(), values.data(), out.size());
    return out;
  } else {
    std::vector<std::uint8_t> out;
    out.reserve(4 * values.size());
    for (std::int32_t v : values) PutU32(out, static_cast<std::uint32_t>(v));
    return out;
  }
}

Result<std::vector<std::int32_t>> DecodeInt32s(std::span<const std::uint8_t> bytes) {
  if (bytes.size() % 4 != 0)
    return MakeError(ErrorCode::kDataLoss, "int32 blob: size ", bytes.size());
  std::vector<std::int32_t> values(bytes.size() / 4);
  if constexpr (std::endian::native == std::endian::little) {
    if (!values.empty()) std::memcpy(values.data(), bytes.data(), bytes.size());
    return values;
  }
  Reader reader(bytes);
  for (std::int32_t& v : values) {
    std::uint32_t u = 0;
    reader.U32(u);
    v = static_cast<std::int32_t>(u);
  }
  return values;
}

std::string FormatDouble(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

std::string EncodeAffine(const Affine2& a) {
  std::string out;
  out.reserve(160);
  out.push_back('[');
  const double values[6] = {a.m00, a.m01, a.m02, a.m10, a.m11, a.m12};
  for (int i = 0; i < 6; ++i) {
    if (i > 0) out.push_back(',');
    out.append(FormatDouble(values[i]));
  }
  out.push_back(']');
  return out;
}

Result<Affine2> DecodeAffine(const std::string& text) {
  double v[6];
  const char* p = text.c_str();
  while (*p == ' ') ++p;
  if (*p != '[') return MakeError(ErrorCode::kDataLoss, "transform: expected '[' in '", text, "'");
  ++p;
  for (int i = 0; i < 6; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(p, &end);
    if (end == p) return MakeError(ErrorCode::kDataLoss, "transform: bad number in '", text, "'");
    p = end;
    while (*p == ' ') ++p;
    const char expected = i < 5 ? ',' : ']';
    if (*p != expected) return MakeError(ErrorCode::kDataLoss, "transform: malformed '", text, "'");
    ++p;
  }
  return Affine2{.m00 = v[0], .m01 = v[1], .m02 = v[2], .m10 = v[3], .m11 = v[4], .m12 = v[5]};
}

std::string EncodeStringArray(const std::vector<std::string>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ',';
    out += JsonQuote(values[i]);
  }
  out += ']';
  return out;
}

Result<std::vector<std::string>> DecodeStringArray(const std::string& text) {
  auto bad = [&text](std::string_view why) {
    return MakeError(ErrorCode::kDataLoss, "string array JSON: ", why, " in '", text.substr(0, 80),
                     "'");
  };
  std::vector<std::string> values;
  std::size_t i = 0;
  auto skip = [&] {
    while (i < text.size() &&
           (text[i] == ' ' || text[i] == '\n' || text[i] == '\t' || text[i] == '\r'))
      ++i;
  };
  skip();
  if (i >= text.size() || text[i] != '[') return bad("expected '['");
  ++i;
  skip();
  if (i < text.size() && text[i] == ']') return values;
  while (true) {
    skip();
    if (i >= text.size() || text[i] != '"') return bad("expected a string");
    ++i;
    std::string value;
    while (true) {
      if (i >= text.size()) return bad("unterminated string");
      char c = text[i++];
      if (c == '"') break;
      if (c != '\\') {
        value += c;
        continue;
      }
      if (i >= text.size()) return bad("bad escape");
      char e = text[i++];
      switch (e) {
        case '"':
          value += '"';
          break;
        case '\\':
          value += '\\';
          break;
        case '/':
          value += '/';
          break;
        case 'n':
          value += '\n';
          break;
        case 't':
          value += '\t';
          break;
        case 'r':
          value += '\r';
          break;
        case 'b':
          value += '\b';
          break;
        case 'f':
          value += '\f';
          break;
        case 'u': {
          if (i + 4 > text.size()) return bad("bad \\u escape");
          unsigned code =
              static_cast<unsigned>(std::strtoul(text.substr(i, 4).c_str(), nullptr, 16));
          i += 4;
          if (code < 0x80) {
            value += static_cast<char>(code);
          } else if (code < 0x800) {
            value += static_cast<char>(0xC0 | (code >> 6));
            value += static_cast<char>(0x80 | (code & 0x3F));
          } else {
            value += static_cast<char>(0xE0 | (code >> 12));
            value += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            value += static_cast<char>(0x80 | (code & 0x3F));
          }
          break;
        }
        default:
          return bad("bad escape");
      }
    }
    values.push_back(std::move(value));
    skip();
    if (i < text.size() && text[i] == ',') {
      ++i;
      continue;
    }
    if (i < text.size() && text[i] == ']') break;
    return bad("expected ',' or ']'");
  }
  return values;
}

}  // namespace reasonnavi::cache::codec
