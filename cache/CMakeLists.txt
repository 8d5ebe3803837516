# The SQLite site bundle and decision store (docs/design.md §2.1: cache -> core; SQLite3 private).
reasonnavi_add_module(cache
  SOURCES
    src/bundle.cpp
    src/codec.cpp
    src/call_log.cpp
    src/decision_log.cpp
    src/goal_store.cpp
    src/redact.cpp
    src/review_edits.cpp
    src/schema.cpp
    src/sqlite_db.cpp
    src/store_common.cpp
  DEPS core
  PRIVATE_LIBS SQLite::SQLite3
)
