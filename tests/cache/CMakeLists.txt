if(NOT TARGET reasonnavi_preprocess)
  message(STATUS "tests/cache not built: decision_store_test needs module preprocess (MergeRooms)")
  return()
endif()
reasonnavi_add_test(cache
  SOURCES
    bundle_test.cpp
    bundle_recovery_test.cpp
    decision_store_test.cpp
    redact_test.cpp
    schema_migration_test.cpp
  LIBS SQLite::SQLite3 reasonnavi::preprocess  # preprocess: the merge geometry ReviewEdits stores
)
# White-box tests (migration from an older schema) use the private schema header.
target_include_directories(reasonnavi_cache_tests PRIVATE ${PROJECT_SOURCE_DIR}/cache/src)
