#include "reasonnavi/cache/bundle.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <future>
#include <set>
#include <span>
#include <system_error>
#include <utility>

#include "bundle_state.hpp"
#include "codec.hpp"
#include "reasonnavi/core/hash.hpp"
#include "schema.hpp"
#include "sqlite_db.hpp"

namespace reasonnavi::cache {
namespace fs = std::filesystem;

namespace {

constexpr int kBusyTimeoutMs = 15000;
constexpr std::string_view kFormatName = "reasonnavi-site-bundle";

// Stored names of enum values; the first is also the name of an out-of-range value.
template <typename E>
using EnumNames = std::array<std::pair<E, std::string_view>, 3>;

constexpr EnumNames<MapSourceKind> kSourceKindNames{{{MapSourceKind::kImage, "image"},
                                                     {MapSourceKind::kRosYaml, "ros_yaml"},
                                                     {MapSourceKind::kDxf, "dxf"}}};
constexpr EnumNames<RenderKind> kRenderKindNames{{{RenderKind::kRoomsOverview, "rooms_overview"},
                                                  {RenderKind::kRoomCrop, "room_crop"},
                                                  {RenderKind::kRoomNodes, "room_nodes"}}};

template <typename E>
std::string_view NameOf(const EnumNames<E>& names, E value) {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return names[0].second;
}

// Errors: kDataLoss naming `column` if `name` is none of `names`.
template <typename E>
Result<E> ParseName(const EnumNames<E>& names, const std::string& name, std::string_view column) {
  for (const auto& [v, n] : names) {
    if (n == name) return v;
  }
  return MakeError(ErrorCode::kDataLoss, column, ": unknown value '", name, "'");
}

std::string_view SourceKindName(MapSourceKind kind) { return NameOf(kSourceKindNames, kind); }

Result<MapSourceKind> ParseSourceKind(const std::string& name) {
  return ParseName(kSourceKindNames, name, "maps.source_kind");
}

std::string_view RenderKindName(RenderKind kind) { return NameOf(kRenderKindNames, kind); }

Result<RenderKind> ParseRenderKind(const std::string& name) {
  return ParseName(kRenderKindNames, name, "renders.kind");
}

std::optional<std::int64_t> OptionalRoom(RoomId id) {
  if (!id.valid()) return std::nullopt;
  return id.value;
}

// Hashes the preprocessed content with length-prefixed fields (not the name, not provenance).
class ContentHasher {
 public:
  void Bytes(std::span<const std::uint8_t> bytes) {
    Size(bytes.size());
    hasher_.Update(bytes);
  }
  void Text(std::string_view text) {
    Size(text.size());
    hasher_.Update(text);
  }
  void Real(double value) { Text(codec::FormatDouble(value)); }
  void Int(std::int64_t value) { Text(std::to_string(value)); }
  std::string Finish() { return ToHex(hasher_.Finish()); }

 private:
  void Size(std::size_t size) { hasher_.Update(std::to_string(size) + ":"); }
  Sha256 hasher_;
};

Status ValidateMap(const SiteMap& map) {
  auto bad = [&map](auto... parts) {
    return MakeError(ErrorCode::kInvalidArgument, "map '", map.name, "': ", parts...);
  };
  if (map.name.empty()) return MakeError(ErrorCode::kInvalidArgument, "map name is empty");
  const GridFrame& frame = map.plan.grid.frame;
  if (frame.rows < 0 || frame.cols < 0) return bad("grid frame has negative size");
  if (map.plan.grid.cells.size() != frame.size()) {
    return bad("plan.grid.cells has ", map.plan.grid.cells.size(), " cells, frame ", frame.rows,
               "x", frame.cols);
  }
  const LabelImage& labels = map.room_labels;
  if (labels.data.size() !=
          static_cast<std::size_t>(labels.rows) * static_cast<std::size_t>(labels.cols) ||
      labels.rows < 0 || labels.cols < 0) {
    return bad("room_labels data size does not match ", labels.rows, "x", labels.cols);
  }
  if (!labels.data.empty() && (labels.rows != frame.rows || labels.cols != frame.cols)) {
    return bad("room_labels is ", labels.rows, "x", labels.cols, ", grid is ", frame.rows, "x",
               frame.cols);
  }
  const auto room_count = static_cast<std::int64_t>(map.rooms.size());
  for (std::size_t i = 0; i < map.rooms.size(); ++i) {
    if (map.rooms[i].id.value != static_cast<std::int64_t>(i)) {
      return bad("rooms[", i, "].id is ", map.rooms[i].id.value, " (ids must be dense 0..K-1)");
    }
  }
  auto room_ok = [room_count](RoomId id) { return !id.valid() || id.value < room_count; };
  auto room_ok_strict = [room_count](RoomId id) { return id.valid() && id.value < room_count; };
  for (std::size_t i = 0; i < map.adjacency.size(); ++i) {
    if (!room_ok_strict(map.adjacency[i].a) || !room_ok_strict(map.adjacency[i].b)) {
      return bad("adjacency[", i, "] names room ", map.adjacency[i].a.value, "/",
                 map.adjacency[i].b.value, " outside 0..", room_count - 1);
    }
  }
  for (std::size_t i = 0; i < map.nodes.size(); ++i) {
    if (map.nodes[i].id.value != static_cast<std::int64_t>(i)) {
      return bad("nodes[", i, "].id is ", map.nodes[i].id.value, " (ids must be dense 0..N-1)");
    }
    if (!room_ok(map.nodes[i].room)) {
      return bad("nodes[", i, "].room is ", map.nodes[i].room.value, ", outside 0..",
                 room_count - 1);
    }
  }
  for (std::size_t i = 0; i < map.renders.size(); ++i) {
    if (!room_ok(map.renders[i].room)) {
      return bad("renders[", i, "].room is ", map.renders[i].room.value, ", outside 0..",
                 room_count - 1);
    }
  }
  return OkStatus();
}

// The encoded children of a map and its content hash, computed before anything is written: the
// maps row is inserted once with its final content_sha256 (an UPDATE afterwards would rewrite
// the whole row, occupancy and label blobs included, and leave their old pages free).
struct EncodedMap {
  // The occupancy and label blobs: views of the map's own arrays when their bytes already are
  // the stored encoding (one byte per CellState; little-endian int32 labels), else of the
  // vectors below. Valid while the map and this struct live.
  std::span<const std::uint8_t> occupancy;
  std::span<const std::uint8_t> labels_blob;
  std::vector<std::uint8_t> labels_copy;  // Big-endian hosts only.
  std::string plan_transform;
  std::vector<std::vector<std::uint8_t>> polygons;  // Per room.
  std::vector<std::vector<std::uint8_t>> doors;     // Per adjacency.
  std::vector<std::string> render_transforms;
  std::vector<std::string> render_sha256;
  std::string content_sha256;
};

// The SHA-256 hex of each render's PNG.
std::vector<std::string> HashPngs(const std::vector<Render>& renders) {
  std::vector<std::string> png_sha256(renders.size());
  for (std::size_t i = 0; i < renders.size(); ++i) {
    png_sha256[i] = Sha256Hex(std::span<const std::uint8_t>(renders[i].png));
  }
  return png_sha256;
}

// The blobs of one map and its content hash, fed in this order: grid, labels, plan, source
// kind, parameters; then per text label, room, adjacency, node and render the fields below
// (unchanged from schema version 1, so a stored content_sha256 stays comparable). Each step
// appends to the hash stream, so they run in the order of Encode.
class MapEncoder {
 public:
  explicit MapEncoder(const SiteMap& map) : map_(map) {}

  EncodedMap Encode() && {
    EncodeRasters();
    // The renders' PNG hashes are independent of the content stream: computed meanwhile.
    std::future<std::vector<std::string>> png_hasher;  // Its destructor waits.
    try {
      if (map_.renders.size() > 1) {
        png_hasher = std::async(std::launch::async, HashPngs, std::cref(map_.renders));
      }
    } catch (const std::system_error&) {
      // No thread: hashed below.
    }
    HashGridAndPlan();
    EncodeRooms();
    EncodeAdjacency();
    HashNodes();
    EncodeRenders(png_hasher.valid() ? png_hasher.get() : HashPngs(map_.renders));
    e_.content_sha256 = hasher_.Finish();
    return std::move(e_);
  }

 private:
  void EncodeRasters() {
    static_assert(sizeof(CellState) == 1, "occupancy blob: one byte per cell");
    e_.occupancy = std::span(reinterpret_cast<const std::uint8_t*>(map_.plan.grid.cells.data()),
                             map_.plan.grid.cells.size());
    if constexpr (std::endian::native == std::endian::little) {
      e_.labels_blob =
          std::span(reinterpret_cast<const std::uint8_t*>(map_.room_labels.data.data()),
                    sizeof(std::int32_t) * map_.room_labels.data.size());
    } else {
      e_.labels_copy = codec::EncodeInt32s(map_.room_labels.data);
      e_.labels_blob = e_.labels_copy;
    }
    e_.plan_transform = codec::EncodeAffine(map_.plan.plan_pixel_to_world);
  }

  void HashGridAndPlan() {
    const GridFrame& frame = map_.plan.grid.frame;
    hasher_.Int(frame.rows);
    hasher_.Int(frame.cols);
    hasher_.Real(frame.resolution_m);
    hasher_.Real(frame.origin.x);
    hasher_.Real(frame.origin.y);
    hasher_.Bytes(e_.occupancy);
    hasher_.Int(map_.room_labels.rows);
    hasher_.Int(map_.room_labels.cols);
    hasher_.Bytes(e_.labels_blob);
    hasher_.Bytes(map_.plan.plan_png);
    hasher_.Text(e_.plan_transform);
    hasher_.Text(SourceKindName(map_.plan.source_kind));
    hasher_.Text(map_.parameters_json);
    for (const TextLabel& label : map_.plan.labels) {
      hasher_.Text(label.text);
      hasher_.Real(label.position.x);
      hasher_.Real(label.position.y);
      hasher_.Real(label.height_m);
    }
  }

  void EncodeRooms() {
    e_.polygons.reserve(map_.rooms.size());
    for (const Room& room : map_.rooms) {
      e_.polygons.push_back(codec::EncodePolygon(room.polygon));
      hasher_.Int(room.id.value);
      hasher_.Int(room.number);
      hasher_.Text(room.name);
      hasher_.Text(room.type);
      hasher_.Bytes(e_.polygons.back());
      hasher_.Real(room.area_m2);
      hasher_.Real(room.label_point.x);
      hasher_.Real(room.label_point.y);
    }
  }

  void EncodeAdjacency() {
    e_.doors.reserve(map_.adjacency.size());
    for (const RoomAdjacency& adjacency : map_.adjacency) {
      e_.doors.push_back(codec::EncodeSegments(adjacency.doors));
      hasher_.Int(adjacency.a.value);
      hasher_.Int(adjacency.b.value);
      hasher_.Real(adjacency.shared_boundary_m);
      hasher_.Bytes(e_.doors.back());
    }
  }

  void HashNodes() {
    for (const NavNode& node : map_.nodes) {
      hasher_.Int(node.id.value);
      hasher_.Int(node.number);
      hasher_.Real(node.position.x);
      hasher_.Real(node.position.y);
      hasher_.Int(node.room.value);
    }
  }

  void EncodeRenders(std::vector<std::string> png_sha256) {
    e_.render_transforms.reserve(map_.renders.size());
    e_.render_sha256 = std::move(png_sha256);
    for (std::size_t i = 0; i < map_.renders.size(); ++i) {
      const Render& render = map_.renders[i];
      e_.render_transforms.push_back(codec::EncodeAffine(render.pixel_to_world));
      hasher_.Text(RenderKindName(render.kind));
      hasher_.Int(render.room.value);
      hasher_.Int(render.width);
      hasher_.Int(render.height);
      hasher_.Text(e_.render_transforms.back());
      hasher_.Text(e_.render_sha256[i]);
    }
  }

  const SiteMap& map_;
  EncodedMap e_;
  ContentHasher hasher_;
};

EncodedMap EncodeMap(const SiteMap& map) { return MapEncoder(map).Encode(); }

// Everything of PutMap except the transaction.
// The id of the map with this name, if there is one.
Result<std::optional<std::int64_t>> FindMapId(sql::Connection& db, const std::string& name) {
  RN_ASSIGN_OR_RETURN(auto find, db.Cached("SELECT id FROM maps WHERE name = ?1"));
  find->Bind(1, name);
  RN_ASSIGN_OR_RETURN(bool row, find->Step());
  if (!row) return std::optional<std::int64_t>{};
  return std::optional<std::int64_t>{find->Int(0)};
}

// Deletes a map's labels, adjacency, nodes, renders and rooms (their children cascade).
Status DeleteMapChildren(sql::Connection& db, std::int64_t map_id) {
  for (const char* table : {"map_labels", "adjacency", "nodes", "renders", "rooms"}) {
    RN_ASSIGN_OR_RETURN(sql::Statement del,
                        db.Prepare(std::string("DELETE FROM ") + table + " WHERE map_id = ?1"));
    del.Bind(1, map_id);
    RN_RETURN_IF_ERROR(del.Run());
  }
  return OkStatus();
}

// Inserts the maps row, or rewrites row `existing` in place; returns its id.
Result<std::int64_t> WriteMapRow(sql::Connection& db, const SiteMap& map, const EncodedMap& encoded,
                                 std::optional<std::int64_t> existing) {
  const GridFrame& frame = map.plan.grid.frame;
  const std::string columns =
      "name, grid_rows, grid_cols, resolution_m, origin_x, origin_y, occupancy, labels_rows, "
      "labels_cols, room_labels, plan_png, plan_transform, source_kind, source_path, "
      "load_notes, parameters_json, prov_source_path, prov_source_sha256, prov_version, "
      "prov_created_utc, content_sha256";
  std::string sql;
  if (existing) {
    sql = "UPDATE maps SET (" + columns +
          ", stored_utc) = (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, "
          "?16, ?17, ?18, ?19, ?20, ?21, strftime('%Y-%m-%dT%H:%M:%fZ','now')) WHERE id = ?22";
  } else {
    sql = "INSERT INTO maps(" + columns +
          ") VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, "
          "?17, ?18, ?19, ?20, ?21)";
  }
  RN_ASSIGN_OR_RETURN(sql::Statement stmt, db.Prepare(sql));
  stmt.Bind(1, map.name)
      .Bind(2, frame.rows)
      .Bind(3, frame.cols)
      .Bind(4, frame.resolution_m)
      .Bind(5, frame.origin.x)
      .Bind(6, frame.origin.y)
      .BindBlobNoCopy(7, encoded.occupancy)
      .Bind(8, map.room_labels.rows)
      .Bind(9, map.room_labels.cols)
      .BindBlobNoCopy(10, encoded.labels_blob)
      .BindBlobNoCopy(11, map.plan.plan_png)
      .Bind(12, encoded.plan_transform)
      .Bind(13, SourceKindName(map.plan.source_kind))
      .Bind(14, map.plan.source_path)
      .Bind(15, map.plan.notes)
      .Bind(16, map.parameters_json)
      .Bind(17, map.provenance.source_path)
      .Bind(18, map.provenance.source_sha256)
      .Bind(19, map.provenance.reasonnavi_version)
      .Bind(20, map.provenance.created_utc)
      .Bind(21, encoded.content_sha256);
  if (existing) stmt.Bind(22, *existing);
  RN_RETURN_IF_ERROR(stmt.Run());
  return existing ? *existing : sqlite3_last_insert_rowid(db.handle());
}

Status InsertMapLabels(sql::Connection& db, std::int64_t map_id, const SiteMap& map) {
  RN_ASSIGN_OR_RETURN(sql::Statement stmt,
                      db.Prepare("INSERT INTO map_labels(map_id, seq, text, x, y, height_m) "
                                 "VALUES(?1, ?2, ?3, ?4, ?5, ?6)"));
  for (std::size_t i = 0; i < map.plan.labels.size(); ++i) {
    const TextLabel& label = map.plan.labels[i];
    stmt.Bind(1, map_id)
        .Bind(2, static_cast<std::int64_t>(i))
        .Bind(3, label.text)
        .Bind(4, label.position.x)
        .Bind(5, label.position.y)
        .Bind(6, label.height_m);
    RN_RETURN_IF_ERROR(stmt.Run());
  }
  return OkStatus();
}

Status InsertRooms(sql::Connection& db, std::int64_t map_id, const SiteMap& map,
                   const EncodedMap& encoded) {
  RN_ASSIGN_OR_RETURN(
      sql::Statement stmt,
      db.Prepare("INSERT INTO rooms(map_id, room, number, name, type, polygon, area_m2, "
                 "centroid_x, centroid_y, label_x, label_y) "
                 "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)"));
  for (std::size_t i = 0; i < map.rooms.size(); ++i) {
    const Room& room = map.rooms[i];
    stmt.Bind(1, map_id)
        .Bind(2, room.id.value)
        .Bind(3, room.number)
        .Bind(4, room.name)
        .Bind(5, room.type)
        .BindBlob(6, encoded.polygons[i])
        .Bind(7, room.area_m2)
        .Bind(8, room.centroid.x)
        .Bind(9, room.centroid.y)
        .Bind(10, room.label_point.x)
        .Bind(11, room.label_point.y);
    RN_RETURN_IF_ERROR(stmt.Run());
  }
  return OkStatus();
}

Status InsertAdjacency(sql::Connection& db, std::int64_t map_id, const SiteMap& map,
                       const EncodedMap& encoded) {
  RN_ASSIGN_OR_RETURN(
      sql::Statement stmt,
      db.Prepare("INSERT INTO adjacency(map_id, room_a, room_b, shared_boundary_m, doors, seq) "
                 "VALUES(?1, ?2, ?3, ?4, ?5, ?6)"));
  for (std::size_t i = 0; i < map.adjacency.size(); ++i) {
    const RoomAdjacency& adjacency = map.adjacency[i];
    stmt.Bind(1, map_id)
        .Bind(2, adjacency.a.value)
        .Bind(3, adjacency.b.value)
        .Bind(4, adjacency.shared_boundary_m)
        .BindBlob(5, encoded.doors[i])
        .Bind(6, static_cast<std::int64_t>(i));
    RN_RETURN_IF_ERROR(stmt.Run());
  }
  return OkStatus();
}

Status InsertNodes(sql::Connection& db, std::int64_t map_id, const SiteMap& map) {
  RN_ASSIGN_OR_RETURN(sql::Statement stmt,
                      db.Prepare("INSERT INTO nodes(map_id, node, number, x, y, room) "
                                 "VALUES(?1, ?2, ?3, ?4, ?5, ?6)"));
  for (const NavNode& node : map.nodes) {
    stmt.Bind(1, map_id)
        .Bind(2, node.id.value)
        .Bind(3, node.number)
        .Bind(4, node.position.x)
        .Bind(5, node.position.y)
        .Bind(6, OptionalRoom(node.room));
    RN_RETURN_IF_ERROR(stmt.Run());
  }
  return OkStatus();
}

Status InsertRenders(sql::Connection& db, std::int64_t map_id, const SiteMap& map,
                     const EncodedMap& encoded) {
  RN_ASSIGN_OR_RETURN(
      sql::Statement stmt,
      db.Prepare("INSERT INTO renders(map_id, seq, kind, room, width, height, transform, png, "
                 "png_sha256) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)"));
  for (std::size_t i = 0; i < map.renders.size(); ++i) {
    const Render& render = map.renders[i];
    stmt.Bind(1, map_id)
        .Bind(2, static_cast<std::int64_t>(i))
        .Bind(3, RenderKindName(render.kind))
        .Bind(4, OptionalRoom(render.room))
        .Bind(5, render.width)
        .Bind(6, render.height)
        .Bind(7, encoded.render_transforms[i])
        .BindBlobNoCopy(8, render.png)
        .Bind(9, encoded.render_sha256[i]);
    RN_RETURN_IF_ERROR(stmt.Run());
  }
  return OkStatus();
}

Result<MapId> PutMapInTransaction(sql::Connection& db, const SiteMap& map) {
  RN_RETURN_IF_ERROR(ValidateMap(map));
  const EncodedMap encoded = EncodeMap(map);
  // Keep the MapId of a map with this name; drop its children (cascades) and rewrite.
  RN_ASSIGN_OR_RETURN(const std::optional<std::int64_t> existing, FindMapId(db, map.name));
  if (existing) RN_RETURN_IF_ERROR(DeleteMapChildren(db, *existing));
  RN_ASSIGN_OR_RETURN(const std::int64_t map_id, WriteMapRow(db, map, encoded, existing));
  RN_RETURN_IF_ERROR(InsertMapLabels(db, map_id, map));
  RN_RETURN_IF_ERROR(InsertRooms(db, map_id, map, encoded));
  RN_RETURN_IF_ERROR(InsertAdjacency(db, map_id, map, encoded));
  RN_RETURN_IF_ERROR(InsertNodes(db, map_id, map));
  RN_RETURN_IF_ERROR(InsertRenders(db, map_id, map, encoded));
  return MapId{map_id};
}

// The first 100 bytes of the database file, read through the connection's own file handle.
// Never through a second descriptor: closing any descriptor of a file drops every POSIX lock
// this process holds on it (fcntl semantics), including the locks of other connections in
// other threads. A writer in another process then believes it is the last connection, and on
// close checkpoints and deletes the write-ahead log that this process is still appending to,
// so its later commits are acknowledged and lost (issue 12, item 1).
Result<std::array<unsigned char, 100>> ReadSqliteHeader(sql::Connection& db, std::uintmax_t size) {
  std::array<unsigned char, 100> header{};
  sqlite3_file* file = nullptr;
  const int rc = sqlite3_file_control(db.handle(), "main", SQLITE_FCNTL_FILE_POINTER, &file);
  if (rc != SQLITE_OK || file == nullptr || file->pMethods == nullptr) {
    return db.MakeErrorFor(rc == SQLITE_OK ? SQLITE_CANTOPEN : rc, "reading the file header");
  }
  const auto want = static_cast<int>(std::min<std::uintmax_t>(size, header.size()));
  const int read = file->pMethods->xRead(file, header.data(), want, 0);
  if (read != SQLITE_OK && read != SQLITE_IOERR_SHORT_READ) {
    return db.MakeErrorFor(read, "reading the file header");
  }
  return header;
}

// Checks the 100-byte SQLite header of a file of `size` bytes. Errors: kDataLoss if the file
// is not an SQLite database or is shorter than the size the header records (truncated).
Status CheckSqliteHeader(const fs::path& path, const std::array<unsigned char, 100>& header,
                         std::uintmax_t size) {
  const auto got = static_cast<std::size_t>(std::min<std::uintmax_t>(size, header.size()));
  static constexpr char kMagic[] = "SQLite format 3";
  if (got < 16 || std::memcmp(header.data(), kMagic, 16) != 0) {
    return MakeError(ErrorCode::kDataLoss, path.string(),
                     ": not an SQLite database (bad header); the file was left unchanged");
  }
  if (got < header.size()) {
    return MakeError(ErrorCode::kDataLoss, path.string(), ": truncated SQLite header (", got,
                     " bytes); the file was left unchanged");
  }
  auto be32 = [&header](std::size_t at) {
    return (static_cast<std::uint32_t>(header[at]) << 24) |
           (static_cast<std::uint32_t>(header[at + 1]) << 16) |
           (static_cast<std::uint32_t>(header[at + 2]) << 8) |
           static_cast<std::uint32_t>(header[at + 3]);
  };
  std::uint64_t page_size = (static_cast<std::uint32_t>(header[16]) << 8) | header[17];
  if (page_size == 1) page_size = 65536;
  const std::uint32_t page_count = be32(28);
  const bool count_valid = be32(24) == be32(92) && page_count > 0;
  std::error_code ec;
  fs::path wal = path;
  wal += "-wal";
  const bool wal_has_frames = fs::exists(wal, ec) && fs::file_size(wal, ec) > 0;
  if (count_valid && !wal_has_frames && page_size * page_count > size) {
    // `size` was measured before the header was read and the WAL looked at. A checkpoint by
    // another process writes page 1 (the new page count) before the pages that extend the
    // file, and empties the WAL only when done: measured again now, after the WAL was found
    // empty, a complete file has its full length and only a truncated one is short.
    const std::uintmax_t now = fs::file_size(path, ec);
    if (ec || page_size * page_count > now) {
      return MakeError(ErrorCode::kDataLoss, path.string(), ": truncated SQLite file (",
                       ec ? size : now, " bytes, header says ", page_size * page_count,
                       "); the file was left unchanged");
    }
  }
  return OkStatus();
}

Result<std::vector<std::string>> UserTables(sql::Connection& db) {
  RN_ASSIGN_OR_RETURN(sql::Statement stmt,
                      db.Prepare("SELECT name FROM sqlite_master WHERE type = 'table' AND "
                                 "name NOT LIKE 'sqlite_%' ORDER BY name"));
  std::vector<std::string> names;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    names.push_back(stmt.Text(0));
  }
  return names;
}

Status CheckFormat(sql::Connection& db) {
  auto stmt = db.Prepare("SELECT value FROM meta WHERE key = 'format'");
  if (!stmt) {
    return MakeError(ErrorCode::kFailedPrecondition, db.path().string(),
                     ": an SQLite file but not a reasonnavi bundle (no meta table)");
  }
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row || stmt->Text(0) != kFormatName) {
    return MakeError(ErrorCode::kFailedPrecondition, db.path().string(),
                     ": an SQLite file but not a reasonnavi bundle (meta.format)");
  }
  return OkStatus();
}

// A file about to be created: its directory must exist and be writable.
Status CheckNewFileDirectory(const fs::path& path) {
  std::error_code ec;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    return MakeError(ErrorCode::kNotFound, path.string(), ": directory ", dir.string(),
                     " does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    return MakeError(ErrorCode::kPermissionDenied, path.string(), ": directory ", dir.string(),
                     " is not writable");
  }
  return OkStatus();
}

// A writer needs the -wal and -shm beside the bundle writable. Another user's read-only open
// creates them as that user's files; SQLite would then fail later with "attempt to write a
// readonly database". Errors: kFailedPrecondition naming the file, its owner and what to do.
Status CheckSideFiles(const fs::path& path) {
  fs::path wal = path;
  wal += "-wal";
  fs::path shm = path;
  shm += "-shm";
  for (const fs::path& side : {wal, shm}) {
    struct stat info {};
    if (::stat(side.c_str(), &info) != 0 || ::access(side.c_str(), W_OK) == 0) continue;
    const bool wal_has_frames = ::stat(wal.c_str(), &info) == 0 && info.st_size > 0;
    (void)::stat(side.c_str(), &info);
    return MakeError(ErrorCode::kFailedPrecondition, path.string(), ": ", side.string(),
                     " belongs to uid ", info.st_uid, " and this process (uid ", ::geteuid(),
                     ") may not write it: another user's read-only open left it. ",
                     wal_has_frames
                         ? "The -wal holds writes: have uid " + std::to_string(info.st_uid) +
                               " open the bundle read-write once, which finishes and removes it"
                         : "When no process has the bundle open, remove " + wal.string() + " and " +
                               shm.string(),
                     ", then retry");
  }
  return OkStatus();
}

// The checks on a bundle file before SQLite opens it; a new file (absent or empty) only with
// kCreate. Returns the size of an existing, non-empty file, whose header Connect checks
// through SQLite's own file handle (see ReadSqliteHeader); nullopt for a new file.
Result<std::optional<std::uintmax_t>> CheckBundleFile(const fs::path& path, OpenMode mode) {
  std::error_code ec;
  bool fresh_file = false;
  std::optional<std::uintmax_t> existing_size;
  if (!fs::exists(path, ec)) {
    if (mode != OpenMode::kCreate) {
      return MakeError(ErrorCode::kNotFound, path.string(), ": no such bundle");
    }
    RN_RETURN_IF_ERROR(CheckNewFileDirectory(path));
    fresh_file = true;
  } else {
    if (fs::is_directory(path, ec)) {
      return MakeError(ErrorCode::kInvalidArgument, path.string(), ": is a directory");
    }
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) {
      return MakeError(ErrorCode::kPermissionDenied, path.string(), ": ", ec.message());
    }
    if (size == 0) {
      if (mode != OpenMode::kCreate) {
        return MakeError(ErrorCode::kDataLoss, path.string(),
                         ": empty file, not a bundle; the file was left unchanged");
      }
      fresh_file = true;
    } else {
      existing_size = size;
    }
  }
  if (mode != OpenMode::kReadOnly && !fresh_file && ::access(path.c_str(), W_OK) != 0) {
    return MakeError(ErrorCode::kPermissionDenied, path.string(),
                     ": file is not writable (open it read-only)");
  }
  if (mode != OpenMode::kReadOnly && !fresh_file) RN_RETURN_IF_ERROR(CheckSideFiles(path));
  return existing_size;
}

int OpenFlags(OpenMode mode, bool memory) {
  if (memory) return SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_MEMORY;
  switch (mode) {
    case OpenMode::kReadOnly:
      return SQLITE_OPEN_READONLY;
    case OpenMode::kReadWrite:
      return SQLITE_OPEN_READWRITE;
    case OpenMode::kCreate:
      return SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  }
  return 0;
}

// "file:/abs/path?immutable=1", with '?', '#' and '%' in the path percent-encoded.
std::string ImmutableUri(const fs::path& path) {
  std::string uri = "file:";
  for (char c : fs::absolute(path).string()) {
    if (c == '?' || c == '#' || c == '%') {
      char buffer[4];
      std::snprintf(buffer, sizeof(buffer), "%%%02X", static_cast<unsigned char>(c));
      uri += buffer;
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

// An open connection and the schema version it reads.
struct Connected {
  std::unique_ptr<sql::Connection> db;
  int version = 0;
};

// Opens the bundle and reads its schema version. A read-only WAL bundle in a read-only
// directory cannot create its -shm file; such a deployment copy cannot change under us, so it
// is opened again as immutable.
Result<Connected> Connect(const fs::path& path, OpenMode mode, bool memory,
                          std::optional<std::uintmax_t> existing_size) {
  Connected out;
  RN_ASSIGN_OR_RETURN(out.db, sql::Connection::Open(path, path.string(), OpenFlags(mode, memory)));
  if (existing_size) {
    // Before SQLite reads anything: a file that is not a bundle is reported, never touched.
    RN_ASSIGN_OR_RETURN(const auto header, ReadSqliteHeader(*out.db, *existing_size));
    RN_RETURN_IF_ERROR(CheckSqliteHeader(path, header, *existing_size));
  }
  sqlite3_busy_timeout(out.db->handle(), kBusyTimeoutMs);
  Result<int> version = schema::ReadUserVersion(*out.db);
  // Only for that case: an immutable connection takes no locks and never reads the WAL, so in
  // a writable directory, where writers may come, it could miss later commits or read pages a
  // checkpoint is rewriting. There the error is reported instead.
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!version && mode == OpenMode::kReadOnly && !memory &&
      version.error().code == ErrorCode::kPermissionDenied && ::access(dir.c_str(), W_OK) != 0) {
    // Immutable mode ignores the WAL, so a WAL with unreplayed transactions must not be skipped.
    std::error_code ec;
    fs::path wal = path;
    wal += "-wal";
    if (fs::exists(wal, ec) && fs::file_size(wal, ec) > 0) {
      return MakeError(ErrorCode::kFailedPrecondition, path.string(),
                       ": has an unfinished write-ahead log (", wal.string(),
                       ") and its directory is read-only; open it read-write once to finish it");
    }
    out.db.reset();
    RN_ASSIGN_OR_RETURN(out.db, sql::Connection::Open(path, ImmutableUri(path),
                                                      SQLITE_OPEN_READONLY | SQLITE_OPEN_URI));
    version = schema::ReadUserVersion(*out.db);
  }
  if (!version) return std::move(version).error();
  out.version = *version;
  return out;
}

// Whether a database of schema `version` with `tables` is a bundle this build can open.
Status CheckSchemaVersion(sql::Connection& db, const fs::path& path, int version,
                          const std::vector<std::string>& tables, bool read_only) {
  const int latest = CurrentSchemaVersion();
  if (version > latest) {
    return MakeError(ErrorCode::kFailedPrecondition, path.string(), ": schema version ", version,
                     " is newer than this reasonnavi understands (", latest,
                     "); upgrade reasonnavi. The file was not modified");
  }
  if (version != 0) return CheckFormat(db);
  if (!tables.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, path.string(),
                     ": an SQLite file but not a reasonnavi bundle (tables: ", tables.front(),
                     "...); the file was not modified");
  }
  if (read_only) {
    return MakeError(ErrorCode::kFailedPrecondition, path.string(),
                     ": an empty database, not a bundle");
  }
  return OkStatus();
}

// Brings a bundle of an older schema `version` (0: a new one) to the current schema.
Status MigrateToCurrent(sql::Connection& db, const fs::path& path, int version, bool read_only,
                        bool memory) {
  const int latest = CurrentSchemaVersion();
  if (version >= latest) return OkStatus();
  if (read_only) {
    return MakeError(ErrorCode::kFailedPrecondition, path.string(), ": schema version ", version,
                     " is older than ", latest, "; open it once read-write to migrate it");
  }
  if (!memory) {
    RN_RETURN_IF_ERROR(db.Exec("PRAGMA journal_mode = WAL"));
  }
  return schema::MigrateTo(db, latest);
}

// The mode SQLite opens an existing bundle with. A read-only SQLite connection to a WAL file
// creates the -wal and -shm files (when the directory allows) but can never remove them: only
// the last connection's close removes them, and it must take a write lock to know it is the
// last. So a kReadOnly open of a file and directory this process may write uses a read-write
// connection made read-only by PRAGMA query_only (Bundle keeps refusing writes too); closing it
// as the last connection leaves site.db alone on disk, as a read-write close does. Where the
// file, its directory or another user's -wal/-shm cannot be written, the connection is
// SQLITE_OPEN_READONLY as before.
OpenMode ConnectionMode(const fs::path& path, OpenMode mode, bool existing_file) {
  if (mode != OpenMode::kReadOnly || !existing_file) return mode;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (::access(path.c_str(), W_OK) != 0 || ::access(dir.c_str(), W_OK) != 0) return mode;
  return CheckSideFiles(path) ? OpenMode::kReadWrite : mode;
}

Result<std::unique_ptr<detail::BundleState>> OpenState(const fs::path& path, OpenMode mode) {
  const bool memory = path == ":memory:";
  std::optional<std::uintmax_t> existing_size;
  if (!memory) {
    RN_ASSIGN_OR_RETURN(existing_size, CheckBundleFile(path, mode));
  }
  const OpenMode connection_mode =
      memory ? mode : ConnectionMode(path, mode, existing_size.has_value());
  RN_ASSIGN_OR_RETURN(Connected connected, Connect(path, connection_mode, memory, existing_size));
  auto state = std::make_unique<detail::BundleState>();
  state->path = path;
  state->read_only = mode == OpenMode::kReadOnly;
  state->db = std::move(connected.db);
  const int version = connected.version;
  if (state->read_only && connection_mode != mode) {
    RN_RETURN_IF_ERROR(state->db->Exec("PRAGMA query_only = ON"));
  }
  RN_ASSIGN_OR_RETURN(std::vector<std::string> tables, UserTables(*state->db));
  RN_RETURN_IF_ERROR(state->db->Exec("PRAGMA foreign_keys = ON"));
  RN_RETURN_IF_ERROR(CheckSchemaVersion(*state->db, path, version, tables, state->read_only));
  RN_RETURN_IF_ERROR(MigrateToCurrent(*state->db, path, version, state->read_only, memory));
  if (!state->read_only && !memory) {
    RN_RETURN_IF_ERROR(state->db->Exec("PRAGMA synchronous = NORMAL"));
  }
  if (!memory) {
    // No memory map: with connections reading the file through a 256 MiB map while another
    // process checkpointed into it, the 20-client page-traffic test failed 3 runs in 40 ("disk
    // I/O error" on reads, acknowledged renames missing from the audit); with pread, 0 in 45.
    // Lookups cost the same (bench/cache_lookup_benchmark.cpp), opening a bundle less.
    RN_RETURN_IF_ERROR(state->db->Exec("PRAGMA mmap_size = 0"));
  }
  return state;
}

Result<MapSummary> ReadSummaryRow(sql::Statement& stmt) {
  MapSummary summary;
  summary.id = MapId{stmt.Int(0)};
  summary.name = stmt.Text(1);
  summary.frame = GridFrame{.rows = static_cast<int>(stmt.Int(2)),
                            .cols = static_cast<int>(stmt.Int(3)),
                            .resolution_m = stmt.Real(4),
                            .origin = {.x = stmt.Real(5), .y = stmt.Real(6)}};
  summary.provenance = Provenance{.source_path = stmt.Text(7),
                                  .source_sha256 = stmt.Text(8),
                                  .reasonnavi_version = stmt.Text(9),
                                  .created_utc = stmt.Text(10)};
  summary.content_sha256 = stmt.Text(11);
  summary.rooms = static_cast<int>(stmt.Int(12));
  summary.nodes = static_cast<int>(stmt.Int(13));
  return summary;
}

constexpr const char* kSummarySelect =
    "SELECT id, name, grid_rows, grid_cols, resolution_m, origin_x, origin_y, prov_source_path, "
    "prov_source_sha256, prov_version, prov_created_utc, content_sha256, "
    "(SELECT count(*) FROM rooms r WHERE r.map_id = maps.id), "
    "(SELECT count(*) FROM nodes n WHERE n.map_id = maps.id) FROM maps";

std::string ListNames(sql::Connection& db) {
  auto stmt = db.Prepare("SELECT name FROM maps ORDER BY id");
  if (!stmt) return "?";
  std::string names;
  while (true) {
    auto row = stmt->Step();
    if (!row || !*row) break;
    if (!names.empty()) names += ", ";
    names.push_back('\'');
    names.append(stmt->Text(0));
    names.push_back('\'');
  }
  return names.empty() ? "none" : names;
}

}  // namespace

int CurrentSchemaVersion() { return schema::Migrations().back().to_version; }

Bundle::Bundle(std::unique_ptr<detail::BundleState> state) : state_(std::move(state)) {}
Bundle::Bundle(Bundle&&) noexcept = default;
Bundle& Bundle::operator=(Bundle&&) noexcept = default;
Bundle::~Bundle() = default;

Result<Bundle> Bundle::Open(const fs::path& path, OpenMode mode) {
  RN_ASSIGN_OR_RETURN(std::unique_ptr<detail::BundleState> state, OpenState(path, mode));
  return Bundle(std::move(state));
}

const fs::path& Bundle::path() const { return state_->path; }
bool Bundle::read_only() const { return state_->read_only; }

Result<int> Bundle::SchemaVersion() const { return schema::ReadUserVersion(*state_->db); }

Result<MapId> Bundle::PutMap(const SiteMap& map) {
  RN_ASSIGN_OR_RETURN(std::vector<MapId> ids, PutMaps({map}));
  return ids.front();
}

Result<std::vector<MapId>> Bundle::PutMaps(const std::vector<SiteMap>& maps) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("write maps"));
  std::set<std::string> names;
  for (const SiteMap& map : maps) {
    RN_RETURN_IF_ERROR(ValidateMap(map));
    if (!names.insert(map.name).second) {
      return MakeError(ErrorCode::kInvalidArgument, "two maps are named '", map.name, "'");
    }
  }
  sql::Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(sql::Transaction txn, sql::Transaction::Begin(db));
  std::vector<MapId> ids;
  for (const SiteMap& map : maps) {
    RN_ASSIGN_OR_RETURN(MapId id, PutMapInTransaction(db, map));
    ids.push_back(id);
  }
  RN_RETURN_IF_ERROR(txn.Commit());
  return ids;
}

Result<std::vector<MapSummary>> Bundle::ListMaps() const {
  RN_ASSIGN_OR_RETURN(auto stmt, state_->db->Cached(std::string(kSummarySelect) + " ORDER BY id"));
  std::vector<MapSummary> maps;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) break;
    RN_ASSIGN_OR_RETURN(MapSummary summary, ReadSummaryRow(*stmt));
    maps.push_back(std::move(summary));
  }
  return maps;
}

Result<MapSummary> Bundle::GetMapSummary(MapId id) const {
  RN_ASSIGN_OR_RETURN(auto stmt,
                      state_->db->Cached(std::string(kSummarySelect) + " WHERE id = ?1"));
  stmt->Bind(1, id.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no map with id ", id.value);
  }
  return ReadSummaryRow(*stmt);
}

Result<MapId> Bundle::FindMap(std::string_view name) const {
  RN_ASSIGN_OR_RETURN(auto stmt, state_->db->Cached("SELECT id FROM maps WHERE name = ?1"));
  stmt->Bind(1, name);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no map named '", name,
                     "' (maps: ", ListNames(*state_->db), ")");
  }
  return MapId{stmt->Int(0)};
}

namespace {

// `where` prefixes the errors about stored data ("<bundle>: map <id>").
Error InMap(const std::string& where, Error error) { return WithContext(std::move(error), where); }

// The maps row: name, grid, labels, plan and provenance. Errors: kNotFound, kDataLoss.
Result<SiteMap> ReadMapRow(sql::Connection& db, std::int64_t map_id, const std::string& path,
                           const std::string& where) {
  SiteMap map;
  RN_ASSIGN_OR_RETURN(
      sql::Statement stmt,
      db.Prepare("SELECT name, grid_rows, grid_cols, resolution_m, origin_x, origin_y, "
                 "occupancy, labels_rows, labels_cols, room_labels, plan_png, plan_transform, "
                 "source_kind, source_path, load_notes, parameters_json, prov_source_path, "
                 "prov_source_sha256, prov_version, prov_created_utc FROM maps WHERE id = ?1"));
  stmt.Bind(1, map_id);
  RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) {
    return MakeError(ErrorCode::kNotFound, path, ": no map with id ", map_id);
  }
  map.name = stmt.Text(0);
  GridFrame& frame = map.plan.grid.frame;
  frame.rows = static_cast<int>(stmt.Int(1));
  frame.cols = static_cast<int>(stmt.Int(2));
  frame.resolution_m = stmt.Real(3);
  frame.origin = Point2{.x = stmt.Real(4), .y = stmt.Real(5)};
  std::vector<std::uint8_t> occupancy = stmt.Blob(6);
  if (occupancy.size() != frame.size()) {
    return InMap(where, MakeError(ErrorCode::kDataLoss, "occupancy blob has ", occupancy.size(),
                                  " cells, frame ", frame.rows, "x", frame.cols));
  }
  map.plan.grid.cells.resize(occupancy.size());
  for (std::size_t i = 0; i < occupancy.size(); ++i) {
    if (occupancy[i] > 2) {
      return InMap(where, MakeError(ErrorCode::kDataLoss, "occupancy cell ", i, " has value ",
                                    static_cast<int>(occupancy[i])));
    }
    map.plan.grid.cells[i] = static_cast<CellState>(occupancy[i]);
  }
  map.room_labels.rows = static_cast<int>(stmt.Int(7));
  map.room_labels.cols = static_cast<int>(stmt.Int(8));
  std::vector<std::uint8_t> labels_blob = stmt.Blob(9);
  auto labels = codec::DecodeInt32s(labels_blob);
  if (!labels) return InMap(where, std::move(labels).error());
  map.room_labels.data = std::move(*labels);
  if (map.room_labels.data.size() != static_cast<std::size_t>(map.room_labels.rows) *
                                         static_cast<std::size_t>(map.room_labels.cols)) {
    return InMap(where, MakeError(ErrorCode::kDataLoss, "room_labels blob size does not match"));
  }
  map.plan.plan_png = stmt.Blob(10);
  auto transform = codec::DecodeAffine(stmt.Text(11));
  if (!transform) return InMap(where, std::move(transform).error());
  map.plan.plan_pixel_to_world = *transform;
  auto kind = ParseSourceKind(stmt.Text(12));
  if (!kind) return InMap(where, std::move(kind).error());
  map.plan.source_kind = *kind;
  map.plan.source_path = stmt.Text(13);
  map.plan.notes = stmt.Text(14);
  map.parameters_json = stmt.Text(15);
  map.provenance = Provenance{.source_path = stmt.Text(16),
                              .source_sha256 = stmt.Text(17),
                              .reasonnavi_version = stmt.Text(18),
                              .created_utc = stmt.Text(19)};
  return map;
}

Result<std::vector<TextLabel>> ReadMapLabels(sql::Connection& db, std::int64_t map_id) {
  std::vector<TextLabel> out;
  RN_ASSIGN_OR_RETURN(sql::Statement stmt,
                      db.Prepare("SELECT text, x, y, height_m FROM map_labels WHERE map_id = ?1 "
                                 "ORDER BY seq"));
  stmt.Bind(1, map_id);
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    out.push_back(TextLabel{.text = stmt.Text(0),
                            .position = {.x = stmt.Real(1), .y = stmt.Real(2)},
                            .height_m = stmt.Real(3)});
  }
  return out;
}

Result<std::vector<Room>> ReadRooms(sql::Connection& db, std::int64_t map_id,
                                    const std::string& where) {
  std::vector<Room> out;
  RN_ASSIGN_OR_RETURN(
      sql::Statement stmt,
      db.Prepare("SELECT room, number, name, type, polygon, area_m2, centroid_x, centroid_y, "
                 "label_x, label_y FROM rooms WHERE map_id = ?1 ORDER BY room"));
  stmt.Bind(1, map_id);
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    Room room;
    room.id = RoomId{stmt.Int(0)};
    room.number = static_cast<int>(stmt.Int(1));
    room.name = stmt.Text(2);
    room.type = stmt.Text(3);
    std::vector<std::uint8_t> blob = stmt.Blob(4);
    auto polygon = codec::DecodePolygon(blob);
    if (!polygon)
      return InMap(
          where, WithContext(std::move(polygon).error(), "room " + std::to_string(room.id.value)));
    room.polygon = std::move(*polygon);
    room.area_m2 = stmt.Real(5);
    room.centroid = Point2{.x = stmt.Real(6), .y = stmt.Real(7)};
    room.label_point = Point2{.x = stmt.Real(8), .y = stmt.Real(9)};
    out.push_back(std::move(room));
  }
  return out;
}

Result<std::vector<RoomAdjacency>> ReadAdjacency(sql::Connection& db, std::int64_t map_id,
                                                 const std::string& where) {
  std::vector<RoomAdjacency> out;
  RN_ASSIGN_OR_RETURN(sql::Statement stmt,
                      db.Prepare("SELECT room_a, room_b, shared_boundary_m, doors FROM "
                                 "adjacency WHERE map_id = ?1 ORDER BY seq"));
  stmt.Bind(1, map_id);
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    RoomAdjacency adjacency;
    adjacency.a = RoomId{stmt.Int(0)};
    adjacency.b = RoomId{stmt.Int(1)};
    adjacency.shared_boundary_m = stmt.Real(2);
    std::vector<std::uint8_t> blob = stmt.Blob(3);
    auto doors = codec::DecodeSegments(blob);
    if (!doors) return InMap(where, std::move(doors).error());
    adjacency.doors = std::move(*doors);
    out.push_back(std::move(adjacency));
  }
  return out;
}

Result<std::vector<NavNode>> ReadNodes(sql::Connection& db, std::int64_t map_id) {
  std::vector<NavNode> out;
  RN_ASSIGN_OR_RETURN(sql::Statement stmt,
                      db.Prepare("SELECT node, number, x, y, room FROM nodes WHERE map_id = ?1 "
                                 "ORDER BY node"));
  stmt.Bind(1, map_id);
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    out.push_back(NavNode{.id = NodeId{stmt.Int(0)},
                          .number = static_cast<int>(stmt.Int(1)),
                          .position = {.x = stmt.Real(2), .y = stmt.Real(3)},
                          .room = RoomId{stmt.OptInt(4).value_or(-1)}});
  }
  return out;
}

Result<std::vector<Render>> ReadRenders(sql::Connection& db, std::int64_t map_id,
                                        const std::string& where) {
  std::vector<Render> out;
  RN_ASSIGN_OR_RETURN(sql::Statement stmt,
                      db.Prepare("SELECT kind, room, width, height, transform, png FROM renders "
                                 "WHERE map_id = ?1 ORDER BY seq"));
  stmt.Bind(1, map_id);
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
    if (!row) break;
    Render render;
    auto kind = ParseRenderKind(stmt.Text(0));
    if (!kind) return InMap(where, std::move(kind).error());
    render.kind = *kind;
    render.room = RoomId{stmt.OptInt(1).value_or(-1)};
    render.width = static_cast<int>(stmt.Int(2));
    render.height = static_cast<int>(stmt.Int(3));
    auto transform = codec::DecodeAffine(stmt.Text(4));
    if (!transform) return InMap(where, std::move(transform).error());
    render.pixel_to_world = *transform;
    render.png = stmt.Blob(5);
    out.push_back(std::move(render));
  }
  return out;
}

}  // namespace

Result<SiteMap> Bundle::GetMap(MapId id) const {
  sql::Connection& db = *state_->db;
  // One read transaction: a concurrent PutMap is seen entirely or not at all.
  RN_RETURN_IF_ERROR(db.Exec("BEGIN"));
  struct EndRead {
    sql::Connection& db;
    ~EndRead() { (void)db.Exec("COMMIT"); }
  } end_read{db};
  const std::string where = state_->path.string() + ": map " + std::to_string(id.value);
  RN_ASSIGN_OR_RETURN(SiteMap map, ReadMapRow(db, id.value, state_->path.string(), where));
  RN_ASSIGN_OR_RETURN(map.plan.labels, ReadMapLabels(db, id.value));
  RN_ASSIGN_OR_RETURN(map.rooms, ReadRooms(db, id.value, where));
  RN_ASSIGN_OR_RETURN(map.adjacency, ReadAdjacency(db, id.value, where));
  RN_ASSIGN_OR_RETURN(map.nodes, ReadNodes(db, id.value));
  RN_ASSIGN_OR_RETURN(map.renders, ReadRenders(db, id.value, where));
  return map;
}

Status Bundle::DeleteMap(MapId id) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("delete a map"));
  sql::Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(sql::Transaction txn, sql::Transaction::Begin(db));
  // Children first where the cascade path passes through composite keys.
  for (const char* sql :
       {"DELETE FROM adjacency WHERE map_id = ?1", "DELETE FROM nodes WHERE map_id = ?1",
        "DELETE FROM maps WHERE id = ?1"}) {
    RN_ASSIGN_OR_RETURN(sql::Statement stmt, db.Prepare(sql));
    stmt.Bind(1, id.value);
    RN_RETURN_IF_ERROR(stmt.Run());
  }
  if (sqlite3_changes(db.handle()) == 0) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no map with id ", id.value);
  }
  return txn.Commit();
}

Status Bundle::IntegrityCheck() const {
  sql::Connection& db = *state_->db;
  std::string findings;
  {
    RN_ASSIGN_OR_RETURN(sql::Statement stmt, db.Prepare("PRAGMA integrity_check"));
    while (true) {
      RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      std::string line = stmt.Text(0);
      if (line != "ok") findings += line + "; ";
    }
  }
  {
    RN_ASSIGN_OR_RETURN(sql::Statement stmt, db.Prepare("PRAGMA foreign_key_check"));
    while (true) {
      RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      findings += "foreign key violation in " + stmt.Text(0) + " rowid " +
                  std::to_string(stmt.Int(1)) + " -> " + stmt.Text(2) + "; ";
    }
  }
  if (!findings.empty()) {
    return MakeError(ErrorCode::kDataLoss, state_->path.string(),
                     ": integrity check failed: ", findings);
  }
  return OkStatus();
}

namespace {

void RemoveDatabaseFiles(const fs::path& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    fs::path file = path;
    file += suffix;
    fs::remove(file, ec);
  }
}

Status FsyncPath(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) {
    return MakeError(ErrorCode::kPermissionDenied, path.string(),
                     ": cannot open for fsync: ", std::strerror(errno));
  }
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0 && !directory) {
    return MakeError(ErrorCode::kUnavailable, path.string(),
                     ": fsync failed: ", std::strerror(saved));
  }
  return OkStatus();
}

// The process umask without changing it (umask(2) would race with other threads): read from
// /proc/self/status, else the common 022.
mode_t CurrentUmask() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Umask:", 0) == 0) {
      return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8));
    }
  }
  return 022;
}

}  // namespace

// Every map valid, no two with the same name.
Status CheckNewMaps(const fs::path& path, const std::vector<SiteMap>& maps) {
  std::set<std::string> names;
  for (const SiteMap& map : maps) {
    RN_RETURN_IF_ERROR(ValidateMap(map));
    if (!names.insert(map.name).second) {
      return MakeError(ErrorCode::kInvalidArgument, path.string(), ": two maps are named '",
                       map.name, "'");
    }
  }
  return OkStatus();
}

namespace {

// A write lock on byte 0 of an open file description (an OFD lock: not dropped when another
// descriptor of the file closes, and outside the bytes SQLite locks). The writer of a
// temporary bundle holds it until the rename, so a temporary whose lock can be taken is
// provably abandoned (its writer was killed). true when the lock was taken.
bool LockByteZero(int fd) {
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  lock.l_start = 0;
  lock.l_len = 1;
  return ::fcntl(fd, F_OFD_SETLK, &lock) == 0;
}

// A temporary bundle file: its path and the descriptor that holds its lock.
struct TempFile {
  fs::path path;
  int fd = -1;
  TempFile() = default;
  TempFile(fs::path p, int f) : path(std::move(p)), fd(f) {}
  TempFile(TempFile&& other) noexcept : path(std::move(other.path)), fd(other.fd) { other.fd = -1; }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  TempFile& operator=(TempFile&&) = delete;
  ~TempFile() {
    if (fd >= 0) ::close(fd);
  }
};

// A new empty file "<path>.tmp-XXXXXX" in `dir` (path's directory), mode 0666 minus the umask,
// locked (LockByteZero) while the TempFile lives.
Result<TempFile> CreateTempFile(const fs::path& path, const fs::path& dir) {
  std::string pattern = path.string() + ".tmp-XXXXXX";
  const int fd = ::mkostemp(pattern.data(), O_CLOEXEC);
  if (fd < 0) {
    const int saved = errno;
    return MakeError(
        saved == EACCES || saved == EPERM || saved == EROFS ? ErrorCode::kPermissionDenied
                                                            : ErrorCode::kUnavailable,
        path.string(), ": cannot create a file in ", dir.string(), ": ", std::strerror(saved));
  }
  TempFile temp(fs::path(pattern), fd);
  // mkstemp creates 0600; a bundle gets the usual mode for new files (0666 minus the umask).
  (void)::fchmod(fd, static_cast<mode_t>(0666 & ~CurrentUmask()));
  if (!LockByteZero(fd)) {
    return MakeError(ErrorCode::kUnavailable, temp.path.string(),
                     ": cannot lock the new file: ", std::strerror(errno));
  }
  return temp;
}

// Whether `name` is "<bundle>.tmp-XXXXXX" (mkstemp's six characters), optionally followed by
// "-wal", "-shm" or "-journal"; `base` receives the name without that suffix.
bool IsTempName(const std::string& name, const std::string& bundle, std::string* base) {
  const std::string prefix = bundle + ".tmp-";
  if (name.size() < prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) return false;
  for (std::size_t i = prefix.size(); i < prefix.size() + 6; ++i) {
    if (std::isalnum(static_cast<unsigned char>(name[i])) == 0) return false;
  }
  const std::string suffix = name.substr(prefix.size() + 6);
  if (!suffix.empty() && suffix != "-wal" && suffix != "-shm" && suffix != "-journal") {
    return false;
  }
  *base = name.substr(0, prefix.size() + 6);
  return true;
}

// Whether the temporary `file` was abandoned: empty or an SQLite file, and no writer holds its
// lock (the descriptor is closed again at once; no SQLite connection of this process has it
// open, since only its writer ever opens a temporary).
bool IsAbandonedTemp(const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  std::array<char, 16> magic{};
  const ssize_t got = ::pread(fd, magic.data(), magic.size(), 0);
  const bool ours =
      got == 0 || (got == 16 && std::memcmp(magic.data(), "SQLite format 3", 16) == 0);
  const bool abandoned = ours && LockByteZero(fd);
  ::close(fd);
  return abandoned;
}

}  // namespace

std::vector<fs::path> RemoveAbandonedTemporaries(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const std::string bundle = path.filename().string();
  std::vector<fs::path> removed;
  std::error_code ec;
  std::set<std::string> bases;
  std::set<std::string> leftovers;  // -wal, -shm, -journal files
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    std::string base;
    if (!IsTempName(name, bundle, &base) || entry.is_symlink(ec)) continue;
    (name == base ? bases : leftovers).insert(name);
  }
  for (const std::string& base : bases) {
    if (!IsAbandonedTemp(dir / base)) continue;
    if (fs::remove(dir / base, ec)) removed.push_back(dir / base);
  }
  for (const std::string& name : leftovers) {
    std::string base;
    (void)IsTempName(name, bundle, &base);
    if (fs::exists(dir / base, ec)) continue;  // Its temporary is alive.
    if (fs::remove(dir / name, ec)) removed.push_back(dir / name);
  }
  return removed;
}

// Writes the schema and `maps` into the empty file `temp`, which ends in WAL mode.
// Nobody else sees the temporary file and a failure deletes it, so the schema and the maps
// are written straight into it: no write-ahead log (which would write every page twice, once
// into the log and once at the checkpoint) and no syncs (one fsync after, before the rename).
// The rollback journal stays in memory, so a failed transaction still rolls back.
Status FillPrivateFile(const fs::path& temp, const std::vector<SiteMap>& maps) {
  constexpr const char* kPrivateFile[] = {"PRAGMA journal_mode = MEMORY",
                                          "PRAGMA synchronous = OFF"};
  {
    RN_ASSIGN_OR_RETURN(std::unique_ptr<sql::Connection> db,
                        sql::Connection::Open(temp, temp.string(), SQLITE_OPEN_READWRITE));
    for (const char* pragma : kPrivateFile) RN_RETURN_IF_ERROR(db->Exec(pragma));
    RN_RETURN_IF_ERROR(schema::MigrateTo(*db, CurrentSchemaVersion()));
  }
  RN_ASSIGN_OR_RETURN(Bundle bundle, Bundle::Open(temp, OpenMode::kReadWrite));
  sql::Connection& db = *bundle.state().db;
  for (const char* pragma : kPrivateFile) RN_RETURN_IF_ERROR(db.Exec(pragma));
  RN_RETURN_IF_ERROR(bundle.PutMaps(maps));
  // Back to WAL like every bundle (recorded in the file header).
  return db.Exec("PRAGMA journal_mode = WAL");
  // Closing the last connection removes the (empty) -wal and -shm files.
}

Status WriteNewBundle(const fs::path& path, const std::vector<SiteMap>& maps) {
  RN_RETURN_IF_ERROR(CheckNewMaps(path, maps));
  std::error_code ec;
  if (fs::exists(path, ec)) {
    RN_ASSIGN_OR_RETURN(Bundle bundle, Bundle::Open(path, OpenMode::kReadWrite));
    RN_ASSIGN_OR_RETURN(std::vector<MapId> ids, bundle.PutMaps(maps));
    (void)ids;
    return OkStatus();
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    return MakeError(ErrorCode::kNotFound, path.string(), ": output directory ", dir.string(),
                     " does not exist");
  }
  // Leftovers of a writer that was killed (kill -9, power loss) before its rename.
  (void)RemoveAbandonedTemporaries(path);
  RN_ASSIGN_OR_RETURN(const TempFile locked, CreateTempFile(path, dir));
  const fs::path& temp = locked.path;
  auto fail = [&temp](Error error) {
    RemoveDatabaseFiles(temp);
    return error;
  };
  if (Status filled = FillPrivateFile(temp, maps); !filled) return fail(std::move(filled).error());
  if (Status synced = FsyncPath(temp, false); !synced) return fail(std::move(synced).error());
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    return fail(MakeError(
        saved == EACCES || saved == EPERM ? ErrorCode::kPermissionDenied : ErrorCode::kUnavailable,
        path.string(), ": cannot rename ", temp.string(), ": ", std::strerror(saved)));
  }
  RemoveDatabaseFiles(temp);  // Leftover -wal/-shm of the temp name, if any.
  (void)FsyncPath(dir, true);
  return OkStatus();
}

}  // namespace reasonnavi::cache
