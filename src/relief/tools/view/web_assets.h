// The page of `relief view` (src/relief/tools/view/web/: index.html, app.js, style.css), embedded
// in the binary at build time (CMakeLists.txt runs cmake/embed_web_assets.cmake whenever a file
// there changes), so the server serves these bytes and nothing from the file system.
#pragma once

#include <span>
#include <string_view>

namespace relief {

struct WebAsset {
  std::string_view path;          // the route: "/index.html", "/app.js", "/style.css"
  std::string_view content_type;  // "text/html; charset=utf-8", ...
  std::string_view bytes;
};

// Every embedded file (defined in the generated web_assets_data.cpp).
std::span<const WebAsset> web_assets();

// The asset served at `path` ("/" is /index.html); null for any other path.
inline const WebAsset* find_web_asset(std::string_view path) {
  if (path == "/") path = "/index.html";
  for (const WebAsset& a : web_assets())
    if (a.path == path) return &a;
  return nullptr;
}

}  // namespace relief
