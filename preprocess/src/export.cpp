// Exports of a preprocessed floor: rooms PNG (16-bit), GeoJSON, nodes CSV, render files.
// See export.hpp. Every file is written to "<path>.tmp" and renamed into place.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "reasonnavi/preprocess/export.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "reasonnavi/core/text.hpp"
#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::preprocess {
namespace {

Status EnsureParent(const std::filesystem::path& path) {
  const std::filesystem::path parent = path.parent_path();
  if (parent.empty()) return OkStatus();
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) {
    return MakeError(ErrorCode::kPermissionDenied, "cannot create directory ", parent.string(),
                     ": ", ec.message());
  }
  return OkStatus();
}

// Writes through a temporary file and renames it over `path`.
Status WriteAtomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  RN_RETURN_IF_ERROR(EnsureParent(path));
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  if (auto status = WriteFileBytes(tmp, bytes); !status.has_value()) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return status.error();
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return MakeError(ErrorCode::kPermissionDenied, "cannot write ", path.string(), ": ",
                     ec.message());
  }
  return OkStatus();
}

Status WriteText(const std::filesystem::path& path, const std::string& text) {
  return WriteAtomically(
      path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                          text.size()));
}

// A closed ring with the requested orientation (RFC 7946 §3.1.6: exterior CCW, holes CW).
std::string Ring(const Polygon2& polygon, bool ccw) {
  std::vector<Point2> v = polygon.vertices;
  if ((SignedArea(polygon) > 0.0) != ccw) std::reverse(v.begin(), v.end());
  if (!v.empty()) v.push_back(v.front());
  std::string ring = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) ring += ",";
    ring += "[" + JsonNumber(v[i].x) + "," + JsonNumber(v[i].y) + "]";
  }
  return ring + "]";
}

const Room* RoomById(const SiteMap& site, RoomId id) {
  for (const Room& r : site.rooms) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

}  // namespace

Status WriteRoomsPng(const SiteMap& site, const std::filesystem::path& path) {
  const GridFrame& frame = site.plan.grid.frame;
  Raster<std::uint16_t> raster(frame.rows, frame.cols, 0);
  if (!site.room_labels.data.empty()) {
    if (site.room_labels.rows != frame.rows || site.room_labels.cols != frame.cols) {
      return MakeError(ErrorCode::kInvalidArgument, "rooms png: room labels are ",
                       site.room_labels.rows, "x", site.room_labels.cols, " but the grid is ",
                       frame.rows, "x", frame.cols);
    }
    for (std::size_t i = 0; i < raster.data.size(); ++i) {
      const std::int32_t label = site.room_labels.data[i];
      if (label < 0 || label > 65535) {
        return MakeError(ErrorCode::kInvalidArgument, "rooms png: room label ", label,
                         " does not fit 16 bits");
      }
      raster.data[i] = static_cast<std::uint16_t>(label);
    }
  }
  auto png = EncodePng16(raster);
  if (!png.has_value()) return WithContext(png.error(), "rooms png " + path.string());
  return WriteAtomically(path, *png);
}

std::string GeoJsonText(const SiteMap& site) {
  std::string out = "{\"type\":\"FeatureCollection\",\"name\":" + JsonQuote(site.name) +
                    ",\n\"crs_note\":\"planar map coordinates in metres (x east, y north), not "
                    "WGS84\",\n\"features\":[";
  bool first = true;
  auto begin_feature = [&]() {
    out += first ? "\n" : ",\n";
    first = false;
  };
  for (const Room& room : site.rooms) {
    begin_feature();
    std::string rings = "[" + Ring(room.polygon.outer, true);
    for (const Polygon2& hole : room.polygon.holes) rings += "," + Ring(hole, false);
    rings += "]";
    out += "{\"type\":\"Feature\",\"id\":\"room-" + std::to_string(room.number) +
           "\",\"geometry\":{\"type\":\"Polygon\",\"coordinates\":" + rings +
           "},\"properties\":{\"kind\":\"room\",\"number\":" + std::to_string(room.number) +
           ",\"name\":" + JsonQuote(room.name) + ",\"type\":" + JsonQuote(room.type) +
           ",\"area_m2\":" + JsonNumber(room.area_m2) + "}}";
  }
  for (const NavNode& node : site.nodes) {
    begin_feature();
    const Room* room = RoomById(site, node.room);
    out += "{\"type\":\"Feature\",\"id\":\"node-" + std::to_string(node.id.value) +
           "\",\"geometry\":{\"type\":\"Point\",\"coordinates\":[" + JsonNumber(node.position.x) +
           "," + JsonNumber(node.position.y) +
           "]},\"properties\":{\"kind\":\"node\",\"number\":" + std::to_string(node.number) +
           ",\"id\":" + std::to_string(node.id.value) +
           ",\"room\":" + (room != nullptr ? std::to_string(room->number) : std::string("null")) +
           "}}";
  }
  return out + "\n]}\n";
}

Status WriteGeoJson(const SiteMap& site, const std::filesystem::path& path) {
  return WriteText(path, GeoJsonText(site));
}

Status WriteNodesCsv(const SiteMap& site, const std::filesystem::path& path) {
  std::string text = "id,number,room,x_m,y_m\n";
  char line[160];
  for (const NavNode& node : site.nodes) {
    const Room* room = RoomById(site, node.room);
    const std::string room_text = room != nullptr ? std::to_string(room->number) : "";
    std::snprintf(line, sizeof line, "%lld,%d,%s,%.4f,%.4f\n",
                  static_cast<long long>(node.id.value), node.number, room_text.c_str(),
                  node.position.x, node.position.y);
    text += line;
  }
  return WriteText(path, text);
}

std::string RenderFileName(const SiteMap& site, const Render& render) {
  if (render.kind == RenderKind::kRoomsOverview) return "overview.png";
  int largest = 0;
  for (const Room& r : site.rooms) largest = std::max(largest, r.number);
  const int width = std::max<int>(2, static_cast<int>(std::to_string(largest).size()));
  const Room* room = RoomById(site, render.room);
  const int number = room != nullptr ? room->number : static_cast<int>(render.room.value + 1);
  std::string digits = std::to_string(number);
  if (static_cast<int>(digits.size()) < width) {
    digits.insert(0, static_cast<std::size_t>(width) - digits.size(), '0');
  }
  return "room_" + digits + (render.kind == RenderKind::kRoomNodes ? "_nodes.png" : ".png");
}

Status WriteRenders(const SiteMap& site, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    return MakeError(ErrorCode::kPermissionDenied, "cannot create render directory ", dir.string(),
                     ec ? ": " + ec.message() : std::string());
  }
  for (const Render& render : site.renders) {
    RN_RETURN_IF_ERROR(WriteAtomically(dir / RenderFileName(site, render), render.png));
  }
  return OkStatus();
}

}  // namespace reasonnavi::preprocess
