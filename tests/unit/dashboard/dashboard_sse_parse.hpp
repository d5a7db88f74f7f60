// Test helper (not a test file): splits a Server-Sent Events byte stream into messages.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace doblab::test {

struct SseMessage {
  std::string id, event;
  nlohmann::json data;
};

// Complete messages (ended by a blank line) are removed from `buffer`; comments are skipped.
inline std::vector<SseMessage> take_sse(std::string& buffer) {
  std::vector<SseMessage> out;
  std::size_t end;
  while ((end = buffer.find("\n\n")) != std::string::npos) {
    const std::string block = buffer.substr(0, end);
    buffer.erase(0, end + 2);
    SseMessage m;
    std::size_t pos = 0;
    bool any = false;
    while (pos <= block.size()) {
      std::size_t nl = block.find('\n', pos);
      if (nl == std::string::npos) nl = block.size();
      const std::string line = block.substr(pos, nl - pos);
      pos = nl + 1;
      if (line.rfind("id: ", 0) == 0) m.id = line.substr(4), any = true;
      else if (line.rfind("event: ", 0) == 0) m.event = line.substr(7), any = true;
      else if (line.rfind("data: ", 0) == 0) m.data = nlohmann::json::parse(line.substr(6)), any = true;
    }
    if (any) out.push_back(std::move(m));
  }
  return out;
}

}  // namespace doblab::test
