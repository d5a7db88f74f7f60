// The dashboard server's HTTP/1.x request head: parsed from the bytes up to and including the
// blank line, refused with the status a client should see. No I/O here (the server,
// dashboard/server.cpp, reads the bytes; tests/fuzz/fuzz_http.cpp drives this alone).
//
//   head      = request-line *( header-line ) CRLF          (bare LF accepted as a line end)
//   request-line = method SP target SP "HTTP/1." digit
//   header-line  = name ":" OWS value OWS                   (no obs-fold: a line starting with
//                                                           SP or HT is refused)
// Limits: a head of at most kMaxHeadBytes, at most kMaxHeaders header lines (431 beyond); a
// method of letters only, a target starting with "/" and printable, a name of token characters
// (400 otherwise); Content-Length an integer of at most 18 digits. The server reads no request
// body: a head that announces one (Content-Length > 0 or any Transfer-Encoding) is answered and
// the connection closed (`has_body`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace doblab::dashboard {

inline constexpr std::size_t kMaxHeadBytes = 16 * 1024;
inline constexpr std::size_t kMaxHeaders = 100;

struct HttpRequest {
  std::string method;  // as sent (case-sensitive, RFC 9110)
  std::string path;    // the target up to '?', not decoded
  int minor = 1;       // HTTP/1.<minor>
  std::vector<std::pair<std::string, std::string>> headers;  // names lower-cased
  bool keep_alive = true;  // 1.1 unless "Connection: close"; 1.0 only with "keep-alive"
  bool has_body = false;

  const std::string* header(std::string_view lower_name) const;
};

struct HttpRefusal {
  int status = 400;
  std::string reason;
};

// `head` ends with the blank line (as found by find_head_end). Exactly one of the two is set.
struct HttpParse {
  std::optional<HttpRequest> request;
  std::optional<HttpRefusal> refusal;
};
HttpParse parse_request_head(std::string_view head);

// The length of the head at the start of `bytes` (through its blank line), or 0 when the blank
// line has not come yet.
std::size_t find_head_end(std::string_view bytes);

// "HTTP/1.1 <status> <reason phrase>\r\n"
std::string status_line(int status);

}  // namespace doblab::dashboard
