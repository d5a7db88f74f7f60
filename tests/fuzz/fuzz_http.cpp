// libFuzzer target: the dashboard server's request head (dashboard/http_request.hpp) on hostile
// bytes. The head is cut where find_head_end says (the server does the same), or the whole input
// when no blank line came. Each head is either a request or a refusal with a 4xx/5xx status,
// never both; what is accepted obeys the grammar and limits of the header comment.
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dashboard/http_request.hpp"

namespace {
#define REQUIRE(c)              \
  do {                          \
    if (!(c)) __builtin_trap(); \
  } while (0)

void check_request(const doblab::dashboard::HttpRequest& r, std::string_view head) {
  REQUIRE(head.size() <= doblab::dashboard::kMaxHeadBytes);
  REQUIRE(!r.method.empty() && !r.path.empty() && r.path.front() == '/');
  REQUIRE(r.path.find('?') == std::string_view::npos);
  REQUIRE(r.minor >= 0 && r.minor <= 9);
  REQUIRE(r.headers.size() <= doblab::dashboard::kMaxHeaders);
  for (const auto& [name, value] : r.headers) {
    REQUIRE(!name.empty());
    for (unsigned char c : name) REQUIRE(std::isupper(c) == 0 && c > 0x20 && c != ':');
    REQUIRE(value.empty() || (value.front() != ' ' && value.back() != ' '));
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::size_t end = doblab::dashboard::find_head_end(bytes);
  REQUIRE(end <= size);
  const std::string_view head = end ? bytes.substr(0, end) : bytes;
  const auto p = doblab::dashboard::parse_request_head(head);
  REQUIRE(p.request.has_value() != p.refusal.has_value());
  if (p.refusal) {
    REQUIRE(p.refusal->status >= 400 && p.refusal->status < 600 && !p.refusal->reason.empty());
    REQUIRE(doblab::dashboard::status_line(p.refusal->status).rfind("HTTP/1.1 ", 0) == 0);
  } else {
    REQUIRE(end != 0);  // no request without its blank line
    check_request(*p.request, head);
  }
  return 0;
}
