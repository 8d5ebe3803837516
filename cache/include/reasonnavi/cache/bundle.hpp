// reasonnavi/cache/bundle.hpp
//
// The site bundle: one SQLite file (WAL, foreign keys on) that holds several maps (floors) of a
// site with their rooms, adjacency, nodes, renders, parameters and provenance, and, through
// decision_store.hpp, the decision cache and the human review trail. The schema is versioned
// (PRAGMA user_version mirrored in the `meta` table) and upgraded by an ordered list of
// migrations, each in one transaction; a file written by a newer reasonnavi is refused, never
// touched. Every write is one `BEGIN IMMEDIATE` transaction and the connection waits on a busy
// timeout, so several processes or threads (each with its own Bundle) can write one file.
//
// Example:
//   RN_RETURN_IF_ERROR(WriteNewBundle("site.db", {ground, first}));       // all or nothing
//   RN_ASSIGN_OR_RETURN(Bundle bundle, Bundle::Open("site.db", OpenMode::kReadOnly));
//   RN_ASSIGN_OR_RETURN(MapId id, bundle.FindMap("ground"));
//   RN_ASSIGN_OR_RETURN(SiteMap map, bundle.GetMap(id));
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::cache {

enum class OpenMode {
  kReadOnly,   // SQLITE_OPEN_READONLY; works on a read-only file or directory. Writes fail.
  kReadWrite,  // The file must exist and be a bundle (or an empty SQLite database).
  kCreate,     // Create the file if missing; an existing file must be a bundle.
};

// The schema version this binary writes; Open migrates older files up to it.
int CurrentSchemaVersion();

struct MapSummary {
  MapId id;
  std::string name;
  int rooms = 0;
  int nodes = 0;
  GridFrame frame;
  Provenance provenance;
  std::string content_sha256;  // Over the preprocessed content (not provenance); see PutMap.

  bool operator==(const MapSummary&) const = default;
};

namespace detail {
struct BundleState;  // The connection and its prepared statements (src/bundle_state.hpp).
}

// Move-only RAII owner of one SQLite connection. Not thread-safe per instance: give each
// thread its own Bundle on the same file.
class Bundle {
 public:
  // ":memory:" gives a private in-memory bundle (tests).
  // Errors: kNotFound (missing file, kReadOnly/kReadWrite); kPermissionDenied (cannot
  // open/create); kDataLoss (not an SQLite file, truncated or corrupt; the file is left
  // unchanged); kFailedPrecondition (an SQLite file that is not a bundle, or a newer schema
  // than CurrentSchemaVersion()); kUnavailable (locked for longer than the busy timeout).
  // Every message names the file.
  static Result<Bundle> Open(const std::filesystem::path& path, OpenMode mode);

  Bundle(Bundle&&) noexcept;
  Bundle& operator=(Bundle&&) noexcept;
  Bundle(const Bundle&) = delete;
  Bundle& operator=(const Bundle&) = delete;
  ~Bundle();

  const std::filesystem::path& path() const;
  bool read_only() const;

  Result<int> SchemaVersion() const;

  // Inserts the map, or replaces the map of the same name (keeping its MapId, so goals and
  // decisions stay attached; decisions made on other content become stale, see
  // decision_store.hpp). One transaction: readers see the old map or the new one.
  // Requires rooms[i].id == i and nodes[i].id == i (dense ids), room references in range,
  // grid cells == frame size, room_labels empty or grid-sized.
  // Errors: kInvalidArgument (naming the field), kPermissionDenied (read-only), kUnavailable.
  Result<MapId> PutMap(const SiteMap& map);
  // Several maps in one transaction (all or none).
  Result<std::vector<MapId>> PutMaps(const std::vector<SiteMap>& maps);

  // Ordered by MapId.
  Result<std::vector<MapSummary>> ListMaps() const;
  // Exactly the SiteMap that was put (operator== on every part).
  // Errors: kNotFound (no such map), kDataLoss (a stored blob does not decode).
  Result<SiteMap> GetMap(MapId id) const;
  Result<MapSummary> GetMapSummary(MapId id) const;
  // Errors: kNotFound naming the map and listing the names present.
  Result<MapId> FindMap(std::string_view name) const;
  // Removes the map with everything attached to it (goals, decisions, reviews).
  // Errors: kNotFound, kPermissionDenied.
  Status DeleteMap(MapId id);

  // PRAGMA integrity_check and PRAGMA foreign_key_check. Errors: kDataLoss with the findings.
  Status IntegrityCheck() const;

  detail::BundleState& state() const { return *state_; }  // For the stores in cache/src only.

 private:
  explicit Bundle(std::unique_ptr<detail::BundleState> state);
  std::unique_ptr<detail::BundleState> state_;
};

// Writes `maps` to `path`, all or nothing. A new path is built in "<path>.tmp-XXXXXX" in the
// same directory, fsynced and renamed into place; on any failure the temp file is removed. An
// existing bundle gets the maps added (or replaced by name) in one transaction; a file that is
// not a valid bundle is never touched.
// Errors: kPermissionDenied (unwritable directory or file, naming the path); kDataLoss /
// kFailedPrecondition (existing file is corrupt or not a bundle); kInvalidArgument (a map is
// malformed, or two maps share a name).
// A new bundle's temporary stays locked by its writer until the rename; the temporaries of
// `path` that a killed writer left are removed first (see RemoveAbandonedTemporaries).
Status WriteNewBundle(const std::filesystem::path& path, const std::vector<SiteMap>& maps);

// Removes what a killed WriteNewBundle left beside `path`: files named
// "<path>.tmp-XXXXXX" (six letters or digits) that are empty or SQLite files and whose
// writer's lock is free, and the -wal, -shm and -journal files of such names whose temporary
// is gone. Nothing else is touched: no other name, no symlink, no temporary a live writer
// holds. Returns the removed paths. Never fails (what cannot be removed is left).
std::vector<std::filesystem::path> RemoveAbandonedTemporaries(const std::filesystem::path& path);

}  // namespace reasonnavi::cache
