#include "dashboard/http_request.hpp"

#include <algorithm>
#include <cctype>

namespace doblab::dashboard {

namespace {

bool is_token_char(unsigned char c) {
  return std::isalnum(c) != 0 || std::string_view("!#$%&'*+-.^_`|~").find(static_cast<char>(c)) != std::string_view::npos;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Splits off one line (without its CR LF or LF); false when no line end is left.
bool take_line(std::string_view& rest, std::string_view& line) {
  const auto lf = rest.find('\n');
  if (lf == std::string_view::npos) return false;
  line = rest.substr(0, lf);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  rest.remove_prefix(lf + 1);
  return true;
}

HttpParse refuse(int status, std::string reason) { return {std::nullopt, HttpRefusal{status, std::move(reason)}}; }

std::optional<HttpRefusal> parse_request_line(std::string_view line, HttpRequest& r) {
  const auto sp1 = line.find(' ');
  const auto sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos) {
    return HttpRefusal{400, "malformed request line"};
  }
  const std::string_view method = line.substr(0, sp1), target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  if (method.empty() || !std::all_of(method.begin(), method.end(), [](unsigned char c) { return std::isupper(c) != 0; })) {
    return HttpRefusal{400, "malformed method"};
  }
  if (target.empty() || target.front() != '/' ||
      !std::all_of(target.begin(), target.end(), [](unsigned char c) { return c > 0x20 && c < 0x7f; })) {
    return HttpRefusal{400, "malformed target"};
  }
  if (version.size() != 8 || version.substr(0, 7) != "HTTP/1." || std::isdigit(static_cast<unsigned char>(version[7])) == 0) {
    return HttpRefusal{505, "only HTTP/1.x"};
  }
  r.method = std::string(method);
  r.path = std::string(target.substr(0, target.find('?')));
  r.minor = version[7] - '0';
  r.keep_alive = r.minor >= 1;
  return std::nullopt;
}

std::optional<HttpRefusal> parse_header_line(std::string_view line, HttpRequest& r) {
  if (line.front() == ' ' || line.front() == '\t') return HttpRefusal{400, "folded header line"};
  const auto colon = line.find(':');
  if (colon == 0 || colon == std::string_view::npos) return HttpRefusal{400, "malformed header line"};
  const std::string_view name = line.substr(0, colon);
  if (!std::all_of(name.begin(), name.end(), [](unsigned char c) { return is_token_char(c); })) {
    return HttpRefusal{400, "malformed header name"};
  }
  r.headers.emplace_back(lower(name), std::string(trim(line.substr(colon + 1))));
  return std::nullopt;
}

// Connection and body from the headers.
std::optional<HttpRefusal> interpret_headers(HttpRequest& r) {
  if (const std::string* c = r.header("connection")) {
    const std::string v = lower(*c);
    if (v.find("close") != std::string::npos) r.keep_alive = false;
    if (v.find("keep-alive") != std::string::npos && r.minor == 0) r.keep_alive = true;
  }
  if (r.header("transfer-encoding")) r.has_body = true;
  if (const std::string* n = r.header("content-length")) {
    if (n->empty() || n->size() > 18 || n->find_first_not_of("0123456789") != std::string::npos) {
      return HttpRefusal{400, "malformed Content-Length"};
    }
    if (n->find_first_not_of('0') != std::string::npos) r.has_body = true;
  }
  return std::nullopt;
}

}  // namespace

const std::string* HttpRequest::header(std::string_view lower_name) const {
  for (const auto& [name, value] : headers) {
    if (name == lower_name) return &value;
  }
  return nullptr;
}

std::size_t find_head_end(std::string_view bytes) {
  for (std::size_t i = bytes.find('\n'); i != std::string_view::npos; i = bytes.find('\n', i + 1)) {
    if (i + 1 < bytes.size() && bytes[i + 1] == '\n') return i + 2;
    if (i + 2 < bytes.size() && bytes[i + 1] == '\r' && bytes[i + 2] == '\n') return i + 3;
  }
  return 0;
}

HttpParse parse_request_head(std::string_view head) {
  if (head.size() > kMaxHeadBytes) return refuse(431, "request head larger than 16 KiB");
  HttpRequest r;
  std::string_view rest = head, line;
  if (!take_line(rest, line)) return refuse(400, "no request line");
  if (auto bad = parse_request_line(line, r)) return {std::nullopt, std::move(bad)};
  while (take_line(rest, line) && !line.empty()) {
    if (r.headers.size() == kMaxHeaders) return refuse(431, "more than 100 request headers");
    if (auto bad = parse_header_line(line, r)) return {std::nullopt, std::move(bad)};
  }
  if (!line.empty()) return refuse(400, "request head without its blank line");
  if (auto bad = interpret_headers(r)) return {std::nullopt, std::move(bad)};
  return {std::move(r), std::nullopt};
}

std::string status_line(int status) {
  const char* phrase = "Error";
  switch (status) {
    case 200: phrase = "OK"; break;
    case 400: phrase = "Bad Request"; break;
    case 403: phrase = "Forbidden"; break;
    case 404: phrase = "Not Found"; break;
    case 405: phrase = "Method Not Allowed"; break;
    case 408: phrase = "Request Timeout"; break;
    case 413: phrase = "Content Too Large"; break;
    case 431: phrase = "Request Header Fields Too Large"; break;
    case 503: phrase = "Service Unavailable"; break;
    case 505: phrase = "HTTP Version Not Supported"; break;
    default: break;
  }
  return "HTTP/1.1 " + std::to_string(status) + " " + phrase + "\r\n";
}

}  // namespace doblab::dashboard
