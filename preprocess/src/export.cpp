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
#include <string_view>
#include <system_error>
#include <vector>

#include "export_files.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::preprocess {
namespace internal {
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

}  // namespace

Status WriteFileAtomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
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

Status WriteTextAtomically(const std::filesystem::path& path, std::string_view text) {
  return WriteFileAtomically(
      path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                          text.size()));
}

}  // namespace internal

namespace {

using internal::WriteFileAtomically;
using internal::WriteTextAtomically;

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
  return WriteFileAtomically(path, *png);
}

std::string LocalCrsWkt(std::string_view site_name) {
  std::string datum;  // WKT doubles a quote inside a quoted name.
  for (const char c : site_name) datum += c == '"' ? std::string("\"\"") : std::string(1, c);
  return "ENGCRS[\"reasonnavi map frame\",EDATUM[\"" + datum +
         " map origin\"],CS[Cartesian,2],AXIS[\"x (E)\",east,ORDER[1],LENGTHUNIT[\"metre\",1]],"
         "AXIS[\"y (N)\",north,ORDER[2],LENGTHUNIT[\"metre\",1]]]";
}

std::string GeoJsonCrsMember(std::string_view site_name) {
  return "\"crs\":{\"type\":\"name\",\"properties\":{\"name\":" +
         JsonQuote(LocalCrsWkt(site_name)) + "}}";
}

namespace {

std::string GridMember(const GridFrame& frame) {
  return "\"grid\":{\"frame\":\"map\",\"units\":\"m\",\"resolution_m\":" +
         JsonNumber(frame.resolution_m) + ",\"origin\":[" + JsonNumber(frame.origin.x) + "," +
         JsonNumber(frame.origin.y) + "],\"rows\":" + std::to_string(frame.rows) +
         ",\"cols\":" + std::to_string(frame.cols) + "}";
}

std::string LineString(Point2 a, Point2 b) {
  return "{\"type\":\"LineString\",\"coordinates\":[[" + JsonNumber(a.x) + "," + JsonNumber(a.y) +
         "],[" + JsonNumber(b.x) + "," + JsonNumber(b.y) + "]]}";
}

std::string RoomFeature(const Room& room) {
  std::string rings = "[" + Ring(room.polygon.outer, true);
  for (const Polygon2& hole : room.polygon.holes) rings += "," + Ring(hole, false);
  rings += "]";
  return "{\"type\":\"Feature\",\"id\":\"room-" + std::to_string(room.number) +
         "\",\"geometry\":{\"type\":\"Polygon\",\"coordinates\":" + rings +
         "},\"properties\":{\"kind\":\"room\",\"number\":" + std::to_string(room.number) +
         ",\"name\":" + JsonQuote(room.name) + ",\"type\":" + JsonQuote(room.type) +
         ",\"area_m2\":" + JsonNumber(room.area_m2) + "}}";
}

std::string NodeFeature(const SiteMap& site, const NavNode& node) {
  const Room* room = RoomById(site, node.room);
  return "{\"type\":\"Feature\",\"id\":\"node-" + std::to_string(node.id.value) +
         "\",\"geometry\":{\"type\":\"Point\",\"coordinates\":[" + JsonNumber(node.position.x) +
         "," + JsonNumber(node.position.y) +
         "]},\"properties\":{\"kind\":\"node\",\"number\":" + std::to_string(node.number) +
         ",\"id\":" + std::to_string(node.id.value) +
         ",\"room\":" + (room != nullptr ? std::to_string(room->number) : std::string("null")) +
         "}}";
}

// The door features and then the adjacency feature of one adjacent pair; `door_seq` numbers
// doors across the whole map.
std::string AdjacencyFeatures(const SiteMap& site, const RoomAdjacency& adj, int& door_seq) {
  const Room* a = RoomById(site, adj.a);
  const Room* b = RoomById(site, adj.b);
  if (a == nullptr || b == nullptr) return "";
  const std::string rooms = "[" + std::to_string(a->number) + "," + std::to_string(b->number) + "]";
  std::string out;
  for (const Segment2& door : adj.doors) {
    out += ",\n{\"type\":\"Feature\",\"id\":\"door-" + std::to_string(++door_seq) +
           "\",\"geometry\":" + LineString(door.a, door.b) +
           ",\"properties\":{\"kind\":\"door\",\"rooms\":" + rooms +
           ",\"width_m\":" + JsonNumber(Distance(door.a, door.b)) + "}}";
  }
  out += ",\n{\"type\":\"Feature\",\"id\":\"adjacency-" + std::to_string(a->number) + "-" +
         std::to_string(b->number) +
         "\",\"geometry\":" + LineString(a->label_point, b->label_point) +
         ",\"properties\":{\"kind\":\"adjacency\",\"rooms\":" + rooms +
         ",\"shared_boundary_m\":" + JsonNumber(adj.shared_boundary_m) +
         ",\"doors\":" + std::to_string(adj.doors.size()) + "}}";
  return out;
}

}  // namespace

std::string GeoJsonText(const SiteMap& site) {
  std::string features;
  for (const Room& room : site.rooms) features += ",\n" + RoomFeature(room);
  for (const NavNode& node : site.nodes) features += ",\n" + NodeFeature(site, node);
  int door_seq = 0;
  for (const RoomAdjacency& adj : site.adjacency) {
    features += AdjacencyFeatures(site, adj, door_seq);
  }
  if (!features.empty()) features.erase(0, 1);  // The first feature's comma.
  return "{\"type\":\"FeatureCollection\",\"name\":" + JsonQuote(site.name) + ",\n" +
         GeoJsonCrsMember(site.name) + ",\n" + GridMember(site.plan.grid.frame) +
         ",\n\"features\":[" + features + "\n]}\n";
}

Status WriteGeoJson(const SiteMap& site, const std::filesystem::path& path) {
  return WriteTextAtomically(path, GeoJsonText(site));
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
  return WriteTextAtomically(path, text);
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
    RN_RETURN_IF_ERROR(WriteFileAtomically(dir / RenderFileName(site, render), render.png));
  }
  return OkStatus();
}

}  // namespace reasonnavi::preprocess
