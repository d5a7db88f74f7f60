// The dashboard page's static files (web/: index.html, app.js, app.css and uPlot from npm),
// embedded into the binary at build time (dashboard/embed_assets.cmake): nothing is fetched at
// run time and an installed binary needs no data directory.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace doblab::dashboard {

struct Asset {
  std::string_view path;          // URL path, e.g. "/app.js"
  std::string_view content_type;
  std::string_view data;
};

const std::vector<Asset>& embedded_assets();
const Asset* find_asset(std::string_view path);
std::size_t embedded_bytes();  // the whole bundle

}  // namespace doblab::dashboard
