#include "schema.hpp"

#include <string>

namespace reasonnavi::cache::schema {
namespace {

// Version 1: the site bundle (issue 2 §8).
constexpr std::string_view kV1 = R"sql(
CREATE TABLE meta(
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
CREATE TABLE maps(
  id                INTEGER PRIMARY KEY,
  name              TEXT NOT NULL UNIQUE,
  grid_rows         INTEGER NOT NULL,
  grid_cols         INTEGER NOT NULL,
  resolution_m      REAL NOT NULL,
  origin_x          REAL NOT NULL,
  origin_y          REAL NOT NULL,
  occupancy         BLOB NOT NULL,     -- rows*cols bytes: 0 free, 1 occupied, 2 unknown
  labels_rows       INTEGER NOT NULL,
  labels_cols       INTEGER NOT NULL,
  room_labels       BLOB NOT NULL,     -- rows*cols int32 little-endian: 0 none, k+1 room k
  plan_png          BLOB NOT NULL,
  plan_transform    TEXT NOT NULL,     -- JSON [m00,m01,m02,m10,m11,m12], pixel -> world [m]
  source_kind       TEXT NOT NULL CHECK(source_kind IN ('image','ros_yaml','dxf')),
  source_path       TEXT NOT NULL,
  load_notes        TEXT NOT NULL,
  parameters_json   TEXT NOT NULL,
  prov_source_path  TEXT NOT NULL,
  prov_source_sha256 TEXT NOT NULL,
  prov_version      TEXT NOT NULL,
  prov_created_utc  TEXT NOT NULL,
  content_sha256    TEXT NOT NULL,     -- over the preprocessed content, not the provenance
  stored_utc        TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);
CREATE TABLE map_labels(
  map_id    INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  seq       INTEGER NOT NULL,
  text      TEXT NOT NULL,
  x         REAL NOT NULL,
  y         REAL NOT NULL,
  height_m  REAL NOT NULL,
  PRIMARY KEY(map_id, seq)
);
CREATE TABLE rooms(
  map_id    INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  room      INTEGER NOT NULL,          -- RoomId (dense 0..K-1)
  number    INTEGER NOT NULL,
  name      TEXT NOT NULL,
  type      TEXT NOT NULL,
  polygon   BLOB NOT NULL,             -- see polygon codec in bundle.cpp
  area_m2   REAL NOT NULL,
  centroid_x REAL NOT NULL,
  centroid_y REAL NOT NULL,
  label_x   REAL NOT NULL,
  label_y   REAL NOT NULL,
  PRIMARY KEY(map_id, room)
);
CREATE TABLE adjacency(
  map_id    INTEGER NOT NULL,
  room_a    INTEGER NOT NULL,
  room_b    INTEGER NOT NULL,
  shared_boundary_m REAL NOT NULL,
  doors     BLOB NOT NULL,             -- n * 4 float64 (ax, ay, bx, by)
  seq       INTEGER NOT NULL,
  PRIMARY KEY(map_id, seq),
  FOREIGN KEY(map_id, room_a) REFERENCES rooms(map_id, room) ON DELETE CASCADE,
  FOREIGN KEY(map_id, room_b) REFERENCES rooms(map_id, room) ON DELETE CASCADE
);
CREATE TABLE nodes(
  map_id    INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  node      INTEGER NOT NULL,          -- NodeId (dense 0..N-1)
  number    INTEGER NOT NULL,
  x         REAL NOT NULL,
  y         REAL NOT NULL,
  room      INTEGER,                   -- NULL: in no room
  PRIMARY KEY(map_id, node),
  FOREIGN KEY(map_id, room) REFERENCES rooms(map_id, room)
);
CREATE INDEX nodes_by_room ON nodes(map_id, room);
CREATE TABLE renders(
  map_id    INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  seq       INTEGER NOT NULL,
  kind      TEXT NOT NULL CHECK(kind IN ('rooms_overview','room_crop','room_nodes')),
  room      INTEGER,
  width     INTEGER NOT NULL,
  height    INTEGER NOT NULL,
  transform TEXT NOT NULL,             -- JSON [m00,m01,m02,m10,m11,m12], pixel -> world [m]
  png       BLOB NOT NULL,
  png_sha256 TEXT NOT NULL,
  PRIMARY KEY(map_id, seq)
);
CREATE INDEX renders_by_room ON renders(map_id, kind, room);
)sql";

// Version 2: the decision cache (issue 3 §8).
constexpr std::string_view kV2 = R"sql(
CREATE TABLE goals(
  id           INTEGER PRIMARY KEY,
  map_id       INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  kind         TEXT NOT NULL CHECK(kind IN ('object','text','image')),
  text         TEXT NOT NULL,
  image_sha256 TEXT NOT NULL DEFAULT '',
  image        BLOB,
  created_utc  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  UNIQUE(map_id, kind, text, image_sha256)
);
CREATE TABLE calls(
  id              INTEGER PRIMARY KEY,
  cache_key       TEXT NOT NULL,
  ok              INTEGER NOT NULL CHECK(ok IN (0,1)),
  provider        TEXT NOT NULL,
  endpoint        TEXT NOT NULL,
  model_requested TEXT NOT NULL,
  model_reported  TEXT NOT NULL,
  request_json    TEXT NOT NULL,       -- secrets removed (RedactSecrets)
  response_body   TEXT NOT NULL,
  http_status     INTEGER NOT NULL,
  latency_ms      REAL NOT NULL,
  tokens_in       INTEGER NOT NULL,
  tokens_out      INTEGER NOT NULL,
  finish_reason   TEXT NOT NULL,
  request_id      TEXT NOT NULL,
  error           TEXT NOT NULL,
  answer_text     TEXT NOT NULL,
  created_utc     TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);
CREATE INDEX calls_by_key ON calls(cache_key, ok, id);
CREATE TABLE decisions(
  id               INTEGER PRIMARY KEY,
  goal_id          INTEGER NOT NULL REFERENCES goals(id) ON DELETE CASCADE,
  map_sha256       TEXT NOT NULL,      -- maps.content_sha256 when decided
  decision_key     TEXT NOT NULL,
  strategy         TEXT NOT NULL,
  reasoners        TEXT NOT NULL,      -- JSON array of reasoner specs
  judge            TEXT NOT NULL,
  room             INTEGER,
  node             INTEGER,
  x                REAL,
  y                REAL,
  alternatives_json TEXT NOT NULL,
  agreed           INTEGER NOT NULL CHECK(agreed IN (0,1)),
  num_calls        INTEGER NOT NULL,
  tokens_in        INTEGER NOT NULL,
  tokens_out       INTEGER NOT NULL,
  status           TEXT NOT NULL CHECK(status IN ('ok','failed')),
  error            TEXT NOT NULL,
  reasoning        TEXT NOT NULL,
  template_version TEXT NOT NULL,
  created_utc      TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  CHECK(status = 'failed' OR (x IS NOT NULL AND y IS NOT NULL)),
  CHECK(status = 'ok' OR error <> '')
);
CREATE INDEX decisions_by_goal ON decisions(goal_id, id);
CREATE INDEX decisions_by_key ON decisions(decision_key, status, id);
CREATE TABLE decision_calls(
  decision_id INTEGER NOT NULL REFERENCES decisions(id) ON DELETE CASCADE,
  ordinal     INTEGER NOT NULL,
  call_id     INTEGER NOT NULL REFERENCES calls(id),
  role        TEXT NOT NULL,
  PRIMARY KEY(decision_id, ordinal)
);
CREATE INDEX decision_calls_by_call ON decision_calls(call_id);
)sql";

// Version 3: human review (issue 6 §2).
constexpr std::string_view kV3 = R"sql(
ALTER TABLE decisions ADD COLUMN needs_rereasoning INTEGER NOT NULL DEFAULT 0;
ALTER TABLE rooms ADD COLUMN merged_into INTEGER;
CREATE TABLE verdicts(
  id          INTEGER PRIMARY KEY,
  decision_id INTEGER NOT NULL REFERENCES decisions(id) ON DELETE CASCADE,
  verdict     TEXT NOT NULL CHECK(verdict IN ('approve','reject')),
  note        TEXT NOT NULL,
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);
CREATE INDEX verdicts_by_decision ON verdicts(decision_id, id);
CREATE TABLE overrides(
  id          INTEGER PRIMARY KEY,
  goal_id     INTEGER NOT NULL REFERENCES goals(id) ON DELETE CASCADE,
  decision_id INTEGER REFERENCES decisions(id) ON DELETE SET NULL,
  node        INTEGER NOT NULL,
  room        INTEGER,
  x           REAL NOT NULL,
  y           REAL NOT NULL,
  map_sha256  TEXT NOT NULL,
  note        TEXT NOT NULL,
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);
CREATE INDEX overrides_by_goal ON overrides(goal_id, id);
CREATE TABLE notes(
  id          INTEGER PRIMARY KEY,
  map_id      INTEGER REFERENCES maps(id) ON DELETE CASCADE,
  target      TEXT NOT NULL,           -- e.g. "map", "room:3", "decision:12", "goal:4"
  text        TEXT NOT NULL,
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);
CREATE TABLE audit(
  id          INTEGER PRIMARY KEY,
  map_id      INTEGER REFERENCES maps(id) ON DELETE CASCADE,
  what        TEXT NOT NULL,           -- e.g. "verdict", "override", "room.name", "room.merge"
  target      TEXT NOT NULL,           -- e.g. "decision:12", "room:3"
  old_value   TEXT NOT NULL,
  new_value   TEXT NOT NULL,
  note        TEXT NOT NULL,
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now'))
);
CREATE INDEX audit_by_map ON audit(map_id, id);
)sql";

// Version 4: typed decision alternatives and the whole call record (issue 11). The
// alternatives_json text of each decision becomes rows of decision_alternatives (CheckV4 has
// refused the migration first if any of it is malformed); calls gain the fields reasoning
// records. Defaults for calls recorded before: api '', attempts 0, tokens_reasoning 0,
// finish_raw '', reasoning_text '', from_cache 0, outcome 'answered' for ok calls and 'error'
// for the others.
constexpr std::string_view kV4 = R"sql(
CREATE TABLE decision_alternatives(
  decision_id INTEGER NOT NULL REFERENCES decisions(id) ON DELETE CASCADE,
  ordinal     INTEGER NOT NULL,        -- rank, 0 first
  node        INTEGER,                 -- NodeId; NULL for a room alternative
  room        INTEGER,                 -- RoomId; NULL if unknown
  number      INTEGER NOT NULL DEFAULT 0,  -- the node's number within its room
  x           REAL,                    -- world [m]; NULL for a room alternative
  y           REAL,
  PRIMARY KEY(decision_id, ordinal),
  CHECK((x IS NULL) = (y IS NULL))
);
INSERT INTO decision_alternatives(decision_id, ordinal, node, room, number, x, y)
  SELECT d.id, CAST(j.key AS INTEGER),
         json_extract(j.value, '$.node'), json_extract(j.value, '$.room'),
         coalesce(json_extract(j.value, '$.number'), 0),
         json_extract(j.value, '$.x'), json_extract(j.value, '$.y')
  FROM decisions d, json_each(d.alternatives_json) j;
ALTER TABLE decisions DROP COLUMN alternatives_json;
ALTER TABLE calls ADD COLUMN api TEXT NOT NULL DEFAULT '';
ALTER TABLE calls ADD COLUMN attempts INTEGER NOT NULL DEFAULT 0;
ALTER TABLE calls ADD COLUMN tokens_reasoning INTEGER NOT NULL DEFAULT 0;
ALTER TABLE calls ADD COLUMN finish_raw TEXT NOT NULL DEFAULT '';
ALTER TABLE calls ADD COLUMN reasoning_text TEXT NOT NULL DEFAULT '';
ALTER TABLE calls ADD COLUMN outcome TEXT NOT NULL DEFAULT 'error';
ALTER TABLE calls ADD COLUMN from_cache INTEGER NOT NULL DEFAULT 0 CHECK(from_cache IN (0,1));
UPDATE calls SET outcome = 'answered' WHERE ok = 1;
UPDATE calls SET finish_reason = 'other'
  WHERE finish_reason NOT IN ('stop','length','content_filter','refusal','other');
)sql";

// The first decision whose alternatives_json kV4 cannot convert without losing something: not
// a JSON array of objects, a member other than node/room/number (integers) and x/y (numbers,
// both or neither).
constexpr std::string_view kV4MalformedAlternatives = R"sql(
SELECT d.id FROM decisions d
WHERE json_valid(d.alternatives_json) = 0 OR json_type(d.alternatives_json) <> 'array'
   OR EXISTS (
     SELECT 1 FROM json_each(d.alternatives_json) j
     WHERE j.type <> 'object'
        OR coalesce(json_type(j.value, '$.node'), 'integer') <> 'integer'
        OR coalesce(json_type(j.value, '$.room'), 'integer') <> 'integer'
        OR coalesce(json_type(j.value, '$.number'), 'integer') <> 'integer'
        OR coalesce(json_type(j.value, '$.x'), 'real') NOT IN ('real', 'integer')
        OR coalesce(json_type(j.value, '$.y'), 'real') NOT IN ('real', 'integer')
        OR (json_type(j.value, '$.x') IS NULL) <> (json_type(j.value, '$.y') IS NULL)
        OR EXISTS (SELECT 1 FROM json_each(j.value) m
                   WHERE m.key NOT IN ('node', 'room', 'number', 'x', 'y')))
ORDER BY d.id LIMIT 1
)sql";

// Refuses the version-4 migration (kDataLoss, naming the decision) when an alternatives_json
// text cannot be converted exactly.
Status CheckV4(sql::Connection& db) {
  RN_ASSIGN_OR_RETURN(sql::Statement stmt, db.Prepare(kV4MalformedAlternatives));
  RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return OkStatus();
  return MakeError(ErrorCode::kDataLoss, db.path().string(), ": decision ", stmt.Int(0),
                   " has malformed alternatives_json (not an array of {node, room, number, x, y} "
                   "objects); the bundle was not "
                   "migrated and is unchanged");
}

}  // namespace

const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> kMigrations = {
      {1, "site bundle: maps, labels, rooms, adjacency, nodes, renders", kV1},
      {2, "decision cache: goals, calls, decisions, decision_calls", kV2},
      {3, "review: verdicts, overrides, notes, audit, room merges", kV3},
      {4, "typed decision alternatives, the whole call record", kV4, &CheckV4},
  };
  return kMigrations;
}

Result<int> ReadUserVersion(sql::Connection& db) {
  RN_ASSIGN_OR_RETURN(sql::Statement stmt, db.Prepare("PRAGMA user_version"));
  RN_ASSIGN_OR_RETURN(bool row, stmt.Step());
  if (!row) return MakeError(ErrorCode::kDataLoss, db.path().string(), ": no user_version");
  return static_cast<int>(stmt.Int(0));
}

Status MigrateTo(sql::Connection& db, int target_version) {
  for (const Migration& migration : Migrations()) {
    if (migration.to_version > target_version) break;
    RN_ASSIGN_OR_RETURN(sql::Transaction txn, sql::Transaction::Begin(db));
    // Re-read inside the write lock: another process may have migrated meanwhile.
    RN_ASSIGN_OR_RETURN(int current, ReadUserVersion(db));
    if (current >= migration.to_version) continue;
    if (current != migration.to_version - 1) {
      return MakeError(ErrorCode::kInternal, db.path().string(), ": schema version ", current,
                       " cannot take migration to ", migration.to_version);
    }
    if (migration.check != nullptr) RN_RETURN_IF_ERROR(migration.check(db));
    Status applied = db.Exec(migration.sql);
    if (!applied) {
      return WithContext(std::move(applied).error(),
                         "migrating to schema " + std::to_string(migration.to_version));
    }
    const std::string version = std::to_string(migration.to_version);
    RN_RETURN_IF_ERROR(db.Exec("PRAGMA user_version = " + version));
    RN_RETURN_IF_ERROR(db.Exec("INSERT INTO meta(key, value) VALUES('schema_version', '" + version +
                               "') ON CONFLICT(key) DO UPDATE SET value = excluded.value"));
    RN_RETURN_IF_ERROR(
        db.Exec("INSERT INTO meta(key, value) VALUES('format', 'reasonnavi-site-bundle') "
                "ON CONFLICT(key) DO NOTHING"));
    RN_RETURN_IF_ERROR(txn.Commit());
  }
  return OkStatus();
}

}  // namespace reasonnavi::cache::schema
