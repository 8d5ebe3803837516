// The review page's static files, embedded into the binary at build time by
// review/cmake/embed_assets.cmake (generated web_assets.cpp). Lookup is by exact path only, so
// no request path can reach the file system.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>

namespace reasonnavi::review::internal {

struct WebAsset {
  const char* path;       // URL path, e.g. "/app.js".
  const char* mime_type;  // Content-Type header value.
  const unsigned char* data;
  std::size_t size;  // [bytes]
};

// Every embedded asset; the storage is static (valid for the whole program).
std::span<const WebAsset> WebAssets();

// The asset with exactly this URL path ("/" means "/index.html"), or nullptr.
inline const WebAsset* FindWebAsset(std::string_view path) {
  if (path == "/") path = "/index.html";
  for (const WebAsset& asset : WebAssets()) {
    if (path == asset.path) return &asset;
  }
  return nullptr;
}

}  // namespace reasonnavi::review::internal
