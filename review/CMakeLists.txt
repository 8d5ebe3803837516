# The map annotation review server and its page (review/web/), embedded into the library at
# build time by cmake/embed_assets.cmake so that `reasonnavi review` serves everything itself.
set(REVIEW_WEB_FILES index.html app.js app.css favicon.svg)
set(review_web_sources "")
foreach(file IN LISTS REVIEW_WEB_FILES)
  list(APPEND review_web_sources ${CMAKE_CURRENT_SOURCE_DIR}/web/${file})
endforeach()
set(review_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(
  OUTPUT ${review_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${review_assets_cpp}
          -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web "-DFILES=${REVIEW_WEB_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${review_web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_assets.cmake
  COMMENT "Embedding the review page (review/web)"
  VERBATIM)

reasonnavi_add_module(review
  SOURCES
    src/server.cpp
    src/review_api.cpp
    src/connection_queue.cpp
    ${review_assets_cpp}
  DEPS core cache preprocess
  PRIVATE_LIBS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads
)
