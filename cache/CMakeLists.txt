# The SQLite site bundle and decision store (DESIGN.md §3: cache -> core; SQLite3 private).
reasonnavi_add_module(cache
  SOURCES
    src/bundle.cpp
    src/codec.cpp
    src/decision_store.cpp
    src/redact.cpp
    src/schema.cpp
    src/sqlite_db.cpp
  DEPS core
  PRIVATE_LIBS SQLite::SQLite3
)
