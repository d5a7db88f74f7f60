#include "dashboard/assets.hpp"

namespace doblab::dashboard {

const Asset* find_asset(std::string_view path) {
  if (path == "/" || path.empty()) path = "/index.html";
  for (const auto& a : embedded_assets()) {
    if (a.path == path) return &a;
  }
  return nullptr;
}

std::size_t embedded_bytes() {
  std::size_t n = 0;
  for (const auto& a : embedded_assets()) n += a.data.size();
  return n;
}

}  // namespace doblab::dashboard
